// Point-list readers (read_points.h). Each format is parsed once, into a Sink: read_point_file
// collects the coordinates as stored, read_points checks them against a tile as they arrive, so
// its messages can still name the line, vertex or row. Text is parsed with from_chars (no
// locale); binary formats are decoded byte by byte (little-endian on any host).
#include "read_points.h"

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
#include <sstream>
#include <string_view>

#include <fmt/format.h>

#include "pdsgen/error.h"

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

[[noreturn]] void too_large(const std::string& path) {
  throw Error(ErrorCode::resource_limit, "input",
              path + ": larger than " + describe_bytes(static_cast<double>(kMaxPointFileBytes)) +
                  ", the most a point list may hold");
}

// The whole file in one allocation of its size (the memory budget counts the file once); a
// directory is refused here, since reading one would look like an empty file. Pipes and other
// streams are read in chunks, up to the same limit (a link to /dev/zero must not grow forever).
std::string read_all(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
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
  std::string data;
  if (S_ISREG(info.st_mode)) {
    if (static_cast<std::uint64_t>(info.st_size) > kMaxPointFileBytes) too_large(path);
    data.reserve(static_cast<std::size_t>(info.st_size));
  }
  char chunk[1 << 16];
  for (;;) {
    const ssize_t got = ::read(fd, chunk, sizeof chunk);
    if (got == 0) break;
    if (got < 0) {
      if (errno == EINTR) continue;
      throw Error(ErrorCode::io, "input", path + ": cannot read: " + std::strerror(errno));
    }
    if (data.size() + static_cast<std::size_t>(got) > kMaxPointFileBytes) too_large(path);
    data.append(chunk, static_cast<std::size_t>(got));
  }
  return data;
}

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// A field quoted in a message, cut so that a binary file does not flood the terminal.
std::string quoted(std::string_view s) {
  return "'" + std::string(s.substr(0, 60)) + (s.size() > 60 ? "...'" : "'");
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

// Hands out the lines of `data` one by one, counting them from 1 and dropping a final '\r'.
class Lines {
 public:
  explicit Lines(std::string_view data) : data_(data) {}
  bool done() const { return pos_ >= data_.size(); }
  std::string_view next() {
    std::size_t end = data_.find('\n', pos_);
    if (end == std::string_view::npos) end = data_.size();
    std::string_view line(data_.data() + pos_, end - pos_);
    pos_ = end + 1;
    ++number_;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
  }
  std::size_t number() const { return number_; }
  std::size_t offset() const { return std::min(pos_, data_.size()); }

 private:
  std::string_view data_;
  std::size_t pos_ = 0;
  std::size_t number_ = 0;
};

// .csv and .txt: one point per line. A .csv may start with the header x,y or x,y,z.
int read_text(const std::string& path, std::string_view data, bool comma, Sink& sink) {
  Lines lines(data);
  int dimension = 0;
  bool first_content = true;
  std::vector<double> point;
  while (!lines.done()) {
    const std::string_view line = lines.next();
    const std::string_view content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    const Where where = line_at(lines.number());
    const std::vector<std::string_view> fields = split(content, comma);
    if (first_content) {
      first_content = false;
      double probe = 0;
      if (comma && parse_double(fields[0], probe) == Parsed::not_number) {
        std::vector<std::string> names;
        for (const std::string_view field : fields) names.push_back(lower(trim(field)));
        if (names == std::vector<std::string>{"x", "y"}) {
          dimension = 2;
        } else if (names == std::vector<std::string>{"x", "y", "z"}) {
          dimension = 3;
        } else {
          bad(path, where, "expected the header x,y or x,y,z, found " + quoted(content));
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
    if (point.size() != static_cast<std::size_t>(dimension)) {
      bad(path, where, fmt::format("expected {} coordinates, found {}", dimension, point.size()));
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
int read_ply(const std::string& path, std::string_view data, PointFile& out, Sink& sink) {
  Lines lines(data);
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
          out.tile =
              std::array<double, 3>{t[0], t.size() > 1 ? t[1] : t[0], t.size() > 2 ? t[2] : 1.0};
        } catch (const Error&) {
          bad(path, where, "bad pdsgen:tile comment " + quoted(value));
        }
      } else if (key == "pdsgen:normalized") {
        out.normalized = value == "true";
      }
    } else if (keyword == "format") {
      std::string kind;
      words >> kind;
      if (kind == "ascii") {
        encoding = Encoding::ascii;
      } else if (kind == "binary_little_endian") {
        encoding = Encoding::binary;
      } else {
        bad(path, where, "unsupported PLY format '" + kind + "' (ascii or binary_little_endian)");
      }
    } else if (keyword == "element") {
      std::string name;
      std::size_t count = 0;
      if (!(words >> name >> count)) bad(path, where, "malformed element line " + quoted(line));
      in_vertex = name == "vertex";
      if (in_vertex) {
        if (vertex_seen) bad(path, where, "a second vertex element");
        vertex_seen = true;
        vertices = count;
      } else if (!vertex_seen && count > 0) {
        bad(path, where, "element '" + name + "' before 'vertex' is not supported");
      }
    } else if (keyword == "property") {
      if (!in_vertex) continue;  // later elements are never read
      std::string type, name;
      words >> type >> name;
      if (type == "list") bad(path, where, "list properties are not supported in 'vertex'");
      const std::size_t size = ply_size(type);
      if (size == 0) bad(path, where, "unknown property type '" + type + "'");
      if ((name == "x" || name == "y" || name == "z") && !is_ply_float(type)) {
        bad(path, where, "coordinate '" + name + "' must be float or double, not " + type);
      }
      properties.push_back({name, size, size == 8});
    } else {
      bad(path, where, "unknown header keyword '" + keyword + "'");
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
int read_npy(const std::string& path, std::string_view data, Sink& sink) {
  const Where header{Where::Kind::header};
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
  if (data.size() < header_start + header_length) bad(path, header, "truncated");
  const std::string dict(data.substr(header_start, header_length));
  // The text after "'key':" (the dictionary np.save writes has no nesting beyond the shape).
  auto value_of = [&](const std::string& key) -> std::string_view {
    const std::size_t at = dict.find("'" + key + "'");
    const std::size_t colon = at == std::string::npos ? at : dict.find(':', at);
    if (colon == std::string::npos) bad(path, header, "no '" + key + "'");
    return trim(std::string_view(dict).substr(colon + 1));
  };
  const std::string_view descr = value_of("descr");
  std::size_t item = 0;
  if (descr.rfind("'<f8'", 0) == 0) {
    item = 8;
  } else if (descr.rfind("'<f4'", 0) == 0) {
    item = 4;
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
std::string extension_of(const std::string& name) {
  const std::size_t slash = name.find_last_of('/');
  const std::size_t dot = name.find_last_of('.');
  const std::string extension =
      dot == std::string::npos || (slash != std::string::npos && dot < slash)
          ? ""
          : lower(std::string_view(name).substr(dot));
  if (extension != ".csv" && extension != ".txt" && extension != ".ply" && extension != ".npy") {
    bad(name, {}, "unknown point-list extension '" + extension + "' (known: .csv .txt .ply .npy)");
  }
  return extension;
}

// Parses `data`, in the format of `name`'s extension, into `sink`; `out` receives the dimension
// and the PLY provenance, not the points.
void parse(const std::string& name, std::string_view data, PointFile& out, Sink& sink) {
  const std::string extension = extension_of(name);
  if (extension == ".csv" || extension == ".txt") {
    out.dimension = read_text(name, data, extension == ".csv", sink);
  } else if (extension == ".ply") {
    out.dimension = read_ply(name, data, out, sink);
  } else {
    out.dimension = read_npy(name, data, sink);
  }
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
  Check(const std::string& path, PointSet& points) : path_(path), points_(points) {}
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
  const std::string& path_;
  PointSet& points_;
};

}  // namespace

PointFile parse_point_file(const std::string& name, std::string_view data) {
  PointFile out;
  Collect sink(out);
  parse(name, data, out, sink);
  return out;
}

PointSet parse_points(const std::string& name, std::string_view data, int dimension,
                      const std::array<double, 3>& extent, Boundary boundary) {
  PointSet points;
  points.dimension = dimension;
  points.extent = extent;
  points.boundary = boundary;
  PointFile file;
  Check sink(name, points);
  parse(name, data, file, sink);
  return points;
}

// The extension is checked before the file is opened, so that a wrong one is reported as such
// even when the file is missing.
PointFile read_point_file(const std::string& path) {
  extension_of(path);
  return parse_point_file(path, read_all(path));
}

PointSet read_points(const std::string& path, int dimension, const std::array<double, 3>& extent,
                     Boundary boundary) {
  extension_of(path);
  return parse_points(path, read_all(path), dimension, extent, boundary);
}

std::vector<double> parse_tile(const std::string& text) {
  std::vector<double> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == 'x' || text[i] == 'X') {
      double v = 0;
      if (parse_double(std::string_view(text).substr(start, i - start), v) != Parsed::ok ||
          !(v > 0) || !std::isfinite(v)) {
        throw Error(ErrorCode::invalid_argument, "tile",
                    "'" + text + "' is not N, WxH or WxHxD with positive numbers");
      }
      out.push_back(v);
      start = i + 1;
    }
  }
  if (out.size() > 3) {
    throw Error(ErrorCode::invalid_argument, "tile", "'" + text + "' has more than 3 extents");
  }
  return out;
}

}  // namespace pdsgen::io
