// Point-list readers (read_points.h). Each format is parsed once, into a Sink: read_point_file
// collects the coordinates as stored, read_points checks them against a tile as they arrive, so
// its messages can still name the line, vertex or row. Text is parsed with from_chars (no
// locale); binary formats are decoded byte by byte (little-endian on any host).
#include "pdsgen/io/read_points.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <sstream>
#include <string_view>
#include <utility>

#include <fmt/format.h>

#include "pdsgen/describe_bytes.h"
#include "pdsgen/error.h"
#include "pdsgen/io/formats.h"
#include "pdsgen/io/provenance.h"

namespace pdsgen::io {
namespace {

// Where a problem is, for messages (see the header for the forms).
struct Where {
  enum class Kind { file, line, vertex, row, header } kind = Kind::file;
  std::size_t n = 0;
};

Where line_at(std::size_t n) {
  return {Where::Kind::line, n};
}

std::string describe(const std::string& path, Where where) {
  switch (where.kind) {
    case Where::Kind::line:
      return fmt::format("{}:{}", path, where.n);
    case Where::Kind::vertex:
      return fmt::format("{}: vertex {}", path, where.n);
    case Where::Kind::row:
      return fmt::format("{}: row {}", path, where.n);
    case Where::Kind::header:
      return path + ": header";
    default:
      return path;
  }
}

[[noreturn]] void bad(const std::string& path, Where where, const std::string& why) {
  throw Error(ErrorCode::invalid_argument, "input", describe(path, where) + ": " + why);
}

// Receives what a parser reads: the dimension once it is known (before any point), then each
// point with its location.
class Sink {
 public:
  virtual ~Sink() = default;
  virtual void begin(int dimension, Where where) = 0;
  virtual void point(const double* p, Where where) = 0;
};

[[noreturn]] void too_large(const std::string& path, std::uint64_t limit) {
  throw Error(ErrorCode::resource_limit, "input",
              path + ": larger than " + describe_bytes(static_cast<double>(limit)) +
                  (limit < kMaxPointFileBytes ? ", the most the memory budget allows (--max-memory)"
                                              : ", the most a point list may hold"));
}

// A line longer than this is no point list (a point is under 80 bytes): a file of NULs or a
// stream without line breaks is refused at its first line instead of read to the limit.
constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;

// The bytes a parser reads: all of them in memory (the parse_ functions), or a descriptor read on
// demand, so that a file is parsed as it arrives (its first bad line ends the read) and never
// more than `limit` bytes of it are held. A regular file is read into one allocation of its
// size (the memory budget counts the file once).
class Source {
 public:
  Source(std::string name, std::string_view data) : name_(std::move(name)), view_(data) {}
  Source(std::string name, int fd, std::uint64_t limit, std::uint64_t size)
      : name_(std::move(name)), fd_(fd), limit_(limit), ended_(false) {
    buffer_.reserve(static_cast<std::size_t>(std::min(size, limit)));
  }
  const std::string& name() const { return name_; }
  std::string_view view() const { return fd_ < 0 ? view_ : std::string_view(buffer_); }
  // Reads one more chunk; false at the end of the input.
  bool more() {
    if (ended_) return false;
    char chunk[1 << 16];
    for (;;) {
      const ssize_t got = ::read(fd_, chunk, sizeof chunk);
      if (got == 0) return ended_ = true, false;
      if (got < 0) {
        if (errno == EINTR) continue;
        throw Error(ErrorCode::io, "input", name_ + ": cannot read: " + std::strerror(errno));
      }
      if (buffer_.size() + static_cast<std::size_t>(got) > limit_) too_large(name_, limit_);
      buffer_.append(chunk, static_cast<std::size_t>(got));
      return true;
    }
  }
  // The first `n` bytes (fewer when the input is shorter).
  std::string_view fill(std::size_t n) {
    while (view().size() < n && more()) {
    }
    return view();
  }

 private:
  std::string name_;
  std::string_view view_;
  int fd_ = -1;
  std::uint64_t limit_ = 0;
  bool ended_ = true;
  std::string buffer_;
};

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

// Text from a file quoted in a message: cut so that a binary file does not flood the terminal,
// and every byte but printable ASCII escaped (\xHH, \\, \'), so that a hostile file cannot
// send escape sequences to the terminal, a NUL does not end the message early, and a
// byte-order mark or a control character is visible.
std::string quoted(std::string_view s) {
  std::string out = "'";
  for (const char c : s.substr(0, 60)) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '\\' || c == '\'') {
      out += '\\';
      out += c;
    } else if (byte >= 0x20 && byte < 0x7f) {
      out += c;
    } else {
      out += fmt::format("\\x{:02x}", byte);
    }
  }
  return out + (s.size() > 60 ? "...'" : "'");
}

enum class Parsed { ok, empty, not_number, out_of_range };

// One whole field as a double; blanks around it and a leading '+' are allowed. "nan" and "inf"
// parse (read_points reports them as not finite).
Parsed parse_double(std::string_view field, double& out) {
  field = trim(field);
  if (field.empty()) return Parsed::empty;
  const char* first = field.data();
  const char* const last = field.data() + field.size();
  if (*first == '+') ++first;  // from_chars takes no leading '+'
  const auto [next, error] = std::from_chars(first, last, out);
  if (error == std::errc::result_out_of_range) return Parsed::out_of_range;
  if (error != std::errc() || next != last) return Parsed::not_number;
  return Parsed::ok;
}

double parse_field(const std::string& path, Where where, std::string_view field) {
  double value = 0;
  switch (parse_double(field, value)) {
    case Parsed::ok:
      return value;
    case Parsed::empty:
      bad(path, where, "empty field");
    case Parsed::out_of_range:
      bad(path, where, quoted(trim(field)) + " is beyond the range of a double");
    default:
      bad(path, where, "not a number: " + quoted(trim(field)));
  }
}

// Fields of a line: separated by commas (.csv; empty fields kept) or by blanks (.txt, PLY).
std::vector<std::string_view> split(std::string_view line, bool comma) {
  std::vector<std::string_view> fields;
  if (comma) {
    std::size_t start = 0;
    for (std::size_t i = 0; i <= line.size(); ++i) {
      if (i == line.size() || line[i] == ',') {
        fields.push_back(line.substr(start, i - start));
        start = i + 1;
      }
    }
    return fields;
  }
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_blank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_blank(line[i])) ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

// Hands out the lines of a source one by one, counting them from 1 and dropping a final '\r'.
// A view stays valid until the next call (reading more may move the buffer).
class Lines {
 public:
  explicit Lines(Source& source) : source_(source) {}
  bool done() { return pos_ >= source_.fill(pos_ + 1).size(); }
  std::string_view next() {
    std::size_t end = source_.view().find('\n', pos_);
    while (end == std::string_view::npos) {
      const std::size_t searched = source_.view().size();
      if (searched - pos_ > kMaxLineBytes) {
        bad(source_.name(), {Where::Kind::line, number_ + 1},
            fmt::format("a line longer than {}: not a point list", describe_bytes(kMaxLineBytes)));
      }
      if (!source_.more()) {
        end = searched;
        break;
      }
      end = source_.view().find('\n', searched);
    }
    const std::string_view data = source_.view();
    std::string_view line(data.data() + pos_, end - pos_);
    pos_ = end + 1;
    ++number_;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
  }
  std::size_t number() const { return number_; }
  std::size_t offset() const { return std::min(pos_, source_.view().size()); }

 private:
  Source& source_;
  std::size_t pos_ = 0;
  std::size_t number_ = 0;
};

// a * b + c, or SIZE_MAX when that overflows: a byte count for Source::fill().
std::size_t saturated(std::size_t a, std::size_t b, std::size_t c) {
  if (b != 0 && a > (SIZE_MAX - c) / b) return SIZE_MAX;
  return a * b + c;
}

// .csv and .txt: one point per line. A .csv may start with the header x,y or x,y,z, and
// ",radius" after it. Standard
// input has no extension: `comma` is then decided by the first line that is not a comment.
int read_text(Source& source, std::optional<bool> comma_known, Sink& sink) {
  const std::string& path = source.name();
  Lines lines(source);
  bool comma = comma_known.value_or(false);
  int dimension = 0;
  std::size_t ignored = 0;  // trailing columns that are no coordinate (a header's "radius")
  bool first_content = true;
  std::vector<double> point;
  while (!lines.done()) {
    std::string_view line = lines.next();
    // The UTF-8 byte-order mark spreadsheet programs put before the first line.
    if (lines.number() == 1 && line.substr(0, 3) == "\xef\xbb\xbf") line.remove_prefix(3);
    const std::string_view content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    const Where where = line_at(lines.number());
    if (first_content && !comma_known) comma = content.find(',') != std::string_view::npos;
    const std::vector<std::string_view> fields = split(content, comma);
    if (first_content) {
      first_content = false;
      double probe = 0;
      if (comma && parse_double(fields[0], probe) == Parsed::not_number) {
        std::vector<std::string> names;
        for (const std::string_view field : fields) names.push_back(lowercase(trim(field)));
        // A last column "radius" (pdsgen's points sampled with a map) is read and ignored.
        if (names.size() > 2 && names.back() == "radius") {
          names.pop_back();
          ignored = 1;
        }
        if (names == std::vector<std::string>{"x", "y"}) {
          dimension = 2;
        } else if (names == std::vector<std::string>{"x", "y", "z"}) {
          dimension = 3;
        } else {
          bad(path, where,
              "expected the header x,y or x,y,z (and optionally ,radius), found " +
                  quoted(content));
        }
        sink.begin(dimension, where);
        continue;
      }
    }
    point.clear();
    for (const std::string_view field : fields) point.push_back(parse_field(path, where, field));
    if (dimension == 0) {
      if (point.size() != 2 && point.size() != 3) {
        bad(path, where, fmt::format("expected 2 or 3 coordinates, found {}", point.size()));
      }
      dimension = static_cast<int>(point.size());
      sink.begin(dimension, where);
    }
    if (point.size() != static_cast<std::size_t>(dimension) + ignored) {
      bad(path, where,
          ignored ? fmt::format("expected {} coordinates and a radius, found {} values", dimension,
                                point.size())
                  : fmt::format("expected {} coordinates, found {}", dimension, point.size()));
    }
    sink.point(point.data(), where);
  }
  return dimension == 0 ? 2 : dimension;
}

template <typename T>
T little_endian(const unsigned char* bytes) {
  using Bits = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
  Bits bits = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) bits |= static_cast<Bits>(bytes[i]) << (8 * i);
  T value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

// Bytes of a PLY scalar type; 0 for an unknown one.
std::size_t ply_size(const std::string& type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" ||
      type == "float32")
    return 4;
  if (type == "double" || type == "float64") return 8;
  return 0;
}

bool is_ply_float(const std::string& type) {
  return type == "float" || type == "double" || type == "float32" || type == "float64";
}

// PLY: a "vertex" element of scalar properties, x y [z] (float or double) among them; other
// elements must come after it or be empty. pdsgen's provenance comments fill `out`'s tile and
// normalized flag.
int read_ply(Source& source, PointFile& out, Sink& sink) {
  const std::string& path = source.name();
  Lines lines(source);
  if (lines.done() || lines.next() != "ply") {
    bad(path, line_at(1), "not a PLY file (no 'ply' magic)");
  }
  enum class Encoding { none, ascii, binary } encoding = Encoding::none;
  struct Property {
    std::string name;
    std::size_t size;
    bool is_double;
  };
  std::vector<Property> properties;
  std::size_t vertices = 0;
  bool in_vertex = false, vertex_seen = false;
  int tile_extents = 0;  // of a pdsgen:tile comment, and its line
  std::size_t tile_line = 0;
  for (;;) {
    if (lines.done()) bad(path, line_at(lines.number()), "the header ends before end_header");
    const std::string line(lines.next());
    const Where where = line_at(lines.number());
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword.empty()) continue;
    if (keyword == "end_header") break;
    if (keyword == "comment" || keyword == "obj_info") {
      std::string key, value;
      words >> key;
      std::getline(words, value);
      value = std::string(trim(value));
      if (key == "pdsgen:tile") {
        try {
          const std::vector<double> t = parse_tile(value);
          tile_extents = static_cast<int>(t.size());
          tile_line = lines.number();
          out.tile =
              std::array<double, 3>{t[0], t.size() > 1 ? t[1] : t[0], t.size() > 2 ? t[2] : 1.0};
        } catch (const Error&) {
          bad(path, where, "bad pdsgen:tile comment " + quoted(value));
        }
      } else if (key == "pdsgen:normalized") {
        out.normalized = value == "true";
      }
    } else if (keyword == "format") {
      std::string kind, version;
      words >> kind >> version;
      if (version != "1.0") {
        bad(path, where, "unsupported PLY version " + quoted(version) + " (1.0)");
      } else if (kind == "ascii") {
        encoding = Encoding::ascii;
      } else if (kind == "binary_little_endian") {
        encoding = Encoding::binary;
      } else {
        bad(path, where,
            "unsupported PLY format " + quoted(kind) + " (ascii or binary_little_endian)");
      }
    } else if (keyword == "element") {
      std::string name, count_text;
      std::size_t count = 0;
      words >> name >> count_text;
      // Digits only: a stream reads "-1" into an unsigned as 2^64 - 1.
      const char* const end = count_text.data() + count_text.size();
      const auto [next, error] = std::from_chars(count_text.data(), end, count);
      if (name.empty() || count_text.empty() || error != std::errc() || next != end) {
        bad(path, where, "malformed element line " + quoted(line));
      }
      in_vertex = name == "vertex";
      if (in_vertex) {
        if (vertex_seen) bad(path, where, "a second vertex element");
        vertex_seen = true;
        vertices = count;
      } else if (!vertex_seen && count > 0) {
        bad(path, where, "element " + quoted(name) + " before 'vertex' is not supported");
      }
    } else if (keyword == "property") {
      if (!in_vertex) continue;  // later elements are never read
      std::string type, name;
      words >> type >> name;
      if (type == "list") bad(path, where, "list properties are not supported in 'vertex'");
      const std::size_t size = ply_size(type);
      if (size == 0) bad(path, where, "unknown property type " + quoted(type));
      for (const Property& earlier : properties) {
        if (earlier.name == name) bad(path, where, "a second vertex property " + quoted(name));
      }
      if ((name == "x" || name == "y" || name == "z") && !is_ply_float(type)) {
        bad(path, where, "coordinate '" + name + "' must be float or double, not " + type);
      }
      properties.push_back({name, size, size == 8});
    } else {
      bad(path, where, "unknown header keyword " + quoted(keyword));
    }
  }
  const Where end_header = line_at(lines.number());
  if (encoding == Encoding::none) bad(path, end_header, "no format line");
  if (!vertex_seen) bad(path, end_header, "no vertex element");
  int column[3] = {-1, -1, -1};
  for (std::size_t i = 0; i < properties.size(); ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      if (properties[i].name == std::string(1, "xyz"[axis])) column[axis] = static_cast<int>(i);
    }
  }
  for (int axis = 0; axis < 2; ++axis) {
    if (column[axis] < 0)
      bad(path, end_header, fmt::format("no '{}' vertex property", "xyz"[axis]));
  }
  const int dimension = column[2] >= 0 ? 3 : 2;
  for (int axis = 0; axis < dimension; ++axis) {
    if (!properties[column[axis]].is_double) out.float_coordinates = true;
  }
  if (tile_extents != 0 && tile_extents != 1 && tile_extents != dimension) {
    bad(path, line_at(tile_line),
        fmt::format("the pdsgen:tile comment has {} extents, the points are {}D", tile_extents,
                    dimension));
  }
  sink.begin(dimension, end_header);
  double p[3];
  if (encoding == Encoding::ascii) {
    for (std::size_t v = 0; v < vertices; ++v) {
      if (lines.done()) {
        bad(path, line_at(lines.number() + 1),
            fmt::format("truncated: the file ends after {} of the {} vertices its header declares",
                        v, vertices));
      }
      const std::string_view line = lines.next();
      const Where where = line_at(lines.number());
      const std::vector<std::string_view> fields = split(line, false);
      if (fields.size() != properties.size()) {
        bad(path, where,
            fmt::format("expected {} values, found {}", properties.size(), fields.size()));
      }
      for (int axis = 0; axis < dimension; ++axis) {
        p[axis] = parse_field(path, where, fields[column[axis]]);
      }
      sink.point(p, where);
    }
    return dimension;
  }
  std::size_t stride = 0;
  std::vector<std::size_t> offset;
  for (const Property& property : properties) {
    offset.push_back(stride);
    stride += property.size;
  }
  const std::size_t header_end = lines.offset();
  const std::string_view data = source.fill(saturated(vertices, stride, header_end));
  const std::size_t available = (data.size() - header_end) / stride;
  if (available < vertices) {
    bad(path, {Where::Kind::vertex, available},
        fmt::format("truncated: the file ends before the {} vertices its header declares",
                    vertices));
  }
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data()) + header_end;
  for (std::size_t v = 0; v < vertices; ++v) {
    for (int axis = 0; axis < dimension; ++axis) {
      const Property& property = properties[column[axis]];
      const unsigned char* at = bytes + v * stride + offset[column[axis]];
      p[axis] = property.is_double ? little_endian<double>(at)
                                   : static_cast<double>(little_endian<float>(at));
    }
    sink.point(p, {Where::Kind::vertex, v});
  }
  return dimension;
}

// .npy versions 1 to 3: little-endian '<f8' or '<f4', C order, shape (N, 2) or (N, 3).
int read_npy(Source& source, PointFile& out, Sink& sink) {
  const std::string& path = source.name();
  const Where header{Where::Kind::header};
  std::string_view data = source.fill(12);
  if (data.size() < 10 || data.compare(0, 6, "\x93NUMPY") != 0) {
    bad(path, header, "not a .npy file (no \\x93NUMPY magic)");
  }
  const auto* u = reinterpret_cast<const unsigned char*>(data.data());
  const int major = u[6];
  std::size_t header_length = 0, header_start = 0;
  if (major == 1) {
    header_length = u[8] | u[9] << 8;
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (data.size() < 12) bad(path, header, "truncated");
    header_length = little_endian<std::uint32_t>(u + 8);
    header_start = 12;
  } else {
    bad(path, header, fmt::format("unsupported .npy version {}", major));
  }
  data = source.fill(header_start + header_length);
  if (data.size() < header_start + header_length) bad(path, header, "truncated");
  const std::string dict(data.substr(header_start, header_length));
  // The text after "'key':" (the dictionary np.save writes has no nesting beyond the shape).
  auto value_of = [&](const std::string& key) -> std::string_view {
    const std::size_t at = dict.find("'" + key + "'");
    const std::size_t colon = at == std::string::npos ? at : dict.find(':', at);
    if (colon == std::string::npos) bad(path, header, "no '" + key + "'");
    // A second one: which counts is ambiguous (Python keeps the last, a reader may take the first).
    if (dict.find("'" + key + "'", at + 1) != std::string::npos) {
      bad(path, header, "'" + key + "' appears twice");
    }
    return trim(std::string_view(dict).substr(colon + 1));
  };
  const std::string_view descr = value_of("descr");
  std::size_t item = 0;
  if (descr.rfind("'<f8'", 0) == 0) {
    item = 8;
  } else if (descr.rfind("'<f4'", 0) == 0) {
    item = 4;
    out.float_coordinates = true;
  } else {
    bad(path, header, "dtype must be little-endian float64 ('<f8') or float32 ('<f4')");
  }
  if (value_of("fortran_order").rfind("False", 0) != 0) {
    bad(path, header, "Fortran-ordered arrays are not supported (save with C order)");
  }
  const std::string_view shape_text = value_of("shape");
  const std::size_t close = shape_text.find(')');
  if (shape_text.empty() || shape_text.front() != '(' || close == std::string_view::npos) {
    bad(path, header, "no shape");
  }
  const std::string_view inner = shape_text.substr(1, close - 1);
  std::vector<std::size_t> shape;
  for (const std::string_view field : split(inner, true)) {
    const std::string_view t = trim(field);
    if (t.empty()) continue;  // the comma of a 1-tuple
    std::size_t value = 0;
    const auto [next, error] = std::from_chars(t.data(), t.data() + t.size(), value);
    if (error != std::errc() || next != t.data() + t.size()) {
      bad(path, header, "malformed shape (" + std::string(inner) + ")");
    }
    shape.push_back(value);
  }
  if (shape.size() != 2 || (shape[1] != 2 && shape[1] != 3)) {
    bad(path, header, "shape (" + std::string(inner) + ") is not (N, 2) or (N, 3)");
  }
  const int dimension = static_cast<int>(shape[1]);
  sink.begin(dimension, header);
  const std::size_t rows = shape[0];
  const std::size_t body = header_start + header_length;
  data = source.fill(saturated(rows, item * dimension, body));
  u = reinterpret_cast<const unsigned char*>(data.data());
  const std::size_t available = (data.size() - body) / (item * dimension);
  if (available < rows) {
    bad(path, {Where::Kind::row, available},
        fmt::format("truncated: the file ends before the {} rows its header declares", rows));
  }
  double p[3];
  for (std::size_t r = 0; r < rows; ++r) {
    for (int axis = 0; axis < dimension; ++axis) {
      const unsigned char* at = u + body + (r * dimension + axis) * item;
      p[axis] =
          item == 8 ? little_endian<double>(at) : static_cast<double>(little_endian<float>(at));
    }
    sink.point(p, {Where::Kind::row, r});
  }
  return dimension;
}

// The format named by `name`'s extension (lower case, with the dot), or a content error.
std::string point_list_extension(const std::string& name) {
  const std::string extension = extension_of(name);
  if (extension != ".csv" && extension != ".txt" && extension != ".ply" && extension != ".npy") {
    bad(name, {}, "unknown point-list extension '" + extension + "' (known: .csv .txt .ply .npy)");
  }
  return extension;
}

// Parses `source` into `sink`: in the format of its name's extension, or for standard input
// (which has none) of its first bytes, PLY and .npy by their magic, text otherwise. `out`
// receives the dimension and the PLY provenance, not the points.
void parse(Source& source, bool standard_input, PointFile& out, Sink& sink) {
  std::string extension;
  if (standard_input) {
    const std::string_view head = source.fill(6).substr(0, 6);
    const std::string_view magic = head.substr(0, 4);
    extension = magic == "ply\n" || magic == "ply\r" ? ".ply" : head == "\x93NUMPY" ? ".npy" : "";
  } else {
    extension = point_list_extension(source.name());
  }
  if (extension == ".ply") {
    out.dimension = read_ply(source, out, sink);
  } else if (extension == ".npy") {
    out.dimension = read_npy(source, out, sink);
  } else {
    const std::optional<bool> comma =
        extension.empty() ? std::nullopt : std::optional<bool>(extension == ".csv");
    out.dimension = read_text(source, comma, sink);
  }
}

// Opens `path` ("-": standard input) and parses it into `sink`, reading at most `limit` bytes.
// Other files than regular ones are refused: a FIFO without a writer would block forever and a
// device would never end; streams come through standard input.
void read_file(const std::string& path, std::uint64_t limit, PointFile& out, Sink& sink) {
  if (path == kStandardInputPath) {
    Source source(kStandardInputName, STDIN_FILENO, limit, 0);
    return parse(source, true, out, sink);
  }
  point_list_extension(
      path);  // a wrong extension is reported as such even when the file is missing
  // O_NONBLOCK: opening a FIFO must not wait for a writer (it is refused below).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw Error(ErrorCode::io, "input", path + ": cannot open: " + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat info;
  if (::fstat(fd, &info) != 0) {
    throw Error(ErrorCode::io, "input", path + ": cannot read: " + std::strerror(errno));
  }
  if (S_ISDIR(info.st_mode)) throw Error(ErrorCode::io, "input", path + ": is a directory");
  if (!S_ISREG(info.st_mode)) {
    throw Error(ErrorCode::io, "input",
                path +
                    ": not a regular file (a FIFO, device or socket); pass a stream on "
                    "standard input as '-'");
  }
  const auto size = static_cast<std::uint64_t>(info.st_size);
  if (size > limit) too_large(path, limit);
  Source source(path, fd, limit, size);
  parse(source, false, out, sink);
}

class Collect final : public Sink {
 public:
  explicit Collect(PointFile& out) : out_(out) {}
  void begin(int dimension, Where) override { dimension_ = dimension; }
  void point(const double* p, Where) override {
    out_.positions.insert(out_.positions.end(), p, p + dimension_);
  }

 private:
  PointFile& out_;
  int dimension_ = 0;
};

class Check final : public Sink {
 public:
  Check(std::string path, PointSet& points) : path_(std::move(path)), points_(points) {}
  void begin(int dimension, Where where) override {
    if (dimension != points_.dimension) {
      bad(path_, where,
          fmt::format("the file holds {}D points, the tile is {}D", dimension, points_.dimension));
    }
  }
  void point(const double* p, Where where) override {
    for (int axis = 0; axis < points_.dimension; ++axis) {
      const double v = p[axis];
      if (!std::isfinite(v)) {
        bad(path_, where, fmt::format("coordinate {} is not finite", "xyz"[axis]));
      }
      if (v < 0 || v >= points_.extent[axis]) {
        bad(path_, where,
            fmt::format("{} = {} is outside the tile [0, {})", "xyz"[axis], v,
                        points_.extent[axis]));
      }
      points_.positions.push_back(v);
    }
    points_.times.push_back(0.0);
  }

 private:
  // A copy: the name may be a temporary (standard input's), which a reference would outlive.
  const std::string path_;
  PointSet& points_;
};

PointSet empty_set(int dimension, const std::array<double, 3>& extent, Boundary boundary) {
  PointSet points;
  points.dimension = dimension;
  points.extent = extent;
  points.boundary = boundary;
  return points;
}

}  // namespace

std::uint64_t point_file_limit(std::uint64_t budget) {
  // The file, then twice (growth) d doubles per 2d bytes.
  constexpr std::uint64_t kMemoryPerFileByte = 1 + 2 * sizeof(double) / 2;
  return std::min(budget / kMemoryPerFileByte, kMaxPointFileBytes);
}

PointFile parse_point_file(const std::string& name, std::string_view data) {
  PointFile out;
  Collect sink(out);
  Source source(name, data);
  parse(source, false, out, sink);
  return out;
}

PointSet parse_points(const std::string& name, std::string_view data, int dimension,
                      const std::array<double, 3>& extent, Boundary boundary) {
  PointSet points = empty_set(dimension, extent, boundary);
  PointFile file;
  Check sink(name, points);
  Source source(name, data);
  parse(source, false, file, sink);
  return points;
}

PointFile read_point_file(const std::string& path, std::uint64_t limit) {
  PointFile out;
  Collect sink(out);
  read_file(path, limit, out, sink);
  return out;
}

PointSet read_points(const std::string& path, int dimension, const std::array<double, 3>& extent,
                     Boundary boundary, std::uint64_t limit) {
  PointSet points = empty_set(dimension, extent, boundary);
  PointFile file;
  Check sink(path == kStandardInputPath ? kStandardInputName : path, points);
  read_file(path, limit, file, sink);
  return points;
}

}  // namespace pdsgen::io
