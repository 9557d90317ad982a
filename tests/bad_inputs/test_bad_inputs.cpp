// The table of bad inputs: every kind of bad option value, conflicting options,
// oversize jobs and malformed --input files, for pdsgen and pdsanalyze, run in process. Each
// row states the exit code and a text the one-line message must contain (the option, or the
// file and line). Every row also checks what holds for all of them: nothing on stdout, exactly
// one line on stderr starting with the tool's name, no file created, well under a second, and
// no large allocation (operator new is counted by helpers/counting_new.cpp: a refusal must not
// touch the memory the job would have needed).
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include <catch2/catch.hpp>

#include "counting_new.h"

#include "cli.h"
#include "harness.h"
#include "images.h"

namespace {

using pdsgen::test::TempDir;

enum class Tool { pdsgen, pdsanalyze };

struct Case {
  Tool tool;
  std::vector<std::string> args;  // "@" is replaced by the fixture directory
  int exit;                       // 2: usage, 1: runtime (unreadable file)
  std::string names;              // the message must contain this ("@" as above)
};

constexpr Tool G = Tool::pdsgen;
constexpr Tool A = Tool::pdsanalyze;

// A version 1.0 .npy file: the header dictionary padded to the declared length, then `body`.
std::string npy(const std::string& dict, const std::string& body) {
  std::string header = dict;
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY\x01";
  out += '\0';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  return out + header + body;
}
std::string npy(const std::string& descr, const std::string& fortran, const std::string& shape,
                const std::string& body) {
  return npy(
      "{'descr': '" + descr + "', 'fortran_order': " + fortran + ", 'shape': " + shape + ", }",
      body);
}
const std::string kZeros(16, '\0');

// Malformed input files, written into the fixture directory. Binary content is spelled with
// escapes; "\0" needs std::string's length constructor, hence the literal operator.
using namespace std::string_literals;
const std::vector<std::pair<std::string, std::string>> kFiles = {
    {"ok.csv", "x,y\n1,2\n3,4\n"},
    {"ok.ply",
     "ply\nformat ascii 1.0\ncomment pdsgen:tile 32x32\nelement vertex 2\n"
     "property float x\nproperty float y\nend_header\n1 2\n3 4\n"},
    {"word.csv", "x,y\n1,2\nfoo,3\n"},
    {"header.csv", "a,b\n1,2\n"},
    {"fields.csv", "x,y\n1,2\n1,2,3\n"},
    {"nan.csv", "x,y\n1,2\nnan,3\n"},
    {"inf.txt", "1 2\ninf 3\n"},
    {"outside.csv", "x,y\n1,2\n40,3\n"},
    {"negative.csv", "x,y\n-1,2\n"},
    {"huge.csv", "x,y\n1e400,2\n"},
    {"empty_field.csv", "x,y\n1,\n"},
    {"one.txt", "1\n"},
    {"four.txt", "1 2 3 4\n"},
    {"three_d.txt", "1 2 3\n"},
    {"junk.txt", "\x7f\x45\x4c\x46\x02\x01\x01\0\0\0\xff\xfe\n"s},
    {"junk.csv", "\x89PNG\r\n\x1a\n\0\0\0\rIHDR"s},
    {"magic.ply", "plx\nformat ascii 1.0\n"},
    {"no_end.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"},
    {"big_endian.ply",
     "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\n"
     "property float y\nend_header\n12345678"},
    {"no_format.ply", "ply\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n"},
    {"list.ply",
     "ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar int i\n"
     "end_header\n"},
    {"type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n"},
    {"uchar.ply",
     "ply\nformat ascii 1.0\nelement vertex 1\nproperty uchar x\n"
     "property float y\nend_header\n1 2\n"},
    {"no_y.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n"},
    {"count.ply", "ply\nformat ascii 1.0\nelement vertex lots\nproperty float x\nend_header\n"},
    {"declared.ply",
     "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\n"
     "property float x\nproperty float y\nend_header\n12345678"},
    {"body.ply",
     "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n"
     "property double y\nend_header\n0123456789abcdef01234567"},
    {"ascii_short.ply",
     "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
     "property float y\nend_header\n1 2\n3 4\n"},
    {"ascii_word.ply",
     "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
     "property float y\nend_header\n1 2\nthree 4\n"},
    {"keyword.ply", "ply\nformat ascii 1.0\nbogus line\nend_header\n"},
    {"magic.npy", "NUMPY\x01\0\x10\0{}"s},
    {"version.npy", "\x93NUMPY\x09\0\x10\0{'descr': '<f8'}\n"s},
    {"short_header.npy", "\x93NUMPY\x01\0\xff\0{'descr': '<f8', "s},
    {"dtype.npy", npy("<i4", "False", "(1, 2)", kZeros)},
    {"endian.npy", npy(">f8", "False", "(1, 2)", kZeros)},
    {"fortran.npy", npy("<f8", "True", "(1, 2)", kZeros)},
    {"shape.npy", npy("<f8", "False", "(1, 4)", kZeros + kZeros)},
    {"flat.npy", npy("<f8", "False", "(8,)", kZeros + kZeros + kZeros + kZeros)},
    {"rows.npy", npy("<f8", "False", "(1000000000000, 2)", kZeros)},
    {"bad_shape.npy", npy("<f8", "False", "(two, 2)", kZeros)},
    {"no_descr.npy", npy("{'shape': (1, 2)}", kZeros)},
    {"nan.npy", npy("<f8", "False", "(1, 2)", "\0\0\0\0\0\0\xf8\x7f\0\0\0\0\0\0\0\0"s)},
    {"points.xyz", "1 2\n"},
    {"minus.ply",
     "ply\nformat ascii 1.0\nelement vertex -1\nproperty float x\nproperty float y\nend_header\n"},
    {"twice.ply",
     "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\n"
     "property float y\nend_header\n1 2 3\n"},
    {"version.ply",
     "ply\nformat ascii 2.0\nelement vertex 1\nproperty float x\nproperty float y\n"
     "end_header\n1 2\n"},
    {"tile_dim.ply",
     "ply\nformat ascii 1.0\ncomment pdsgen:tile 32x32x32\nelement vertex 1\nproperty float x\n"
     "property float y\nend_header\n1 2\n"},
    {"descr_twice.npy",
     npy("{'descr': '<f8', 'descr': '<f4', 'fortran_order': False, 'shape': (1, 2), }", kZeros)},
    // A terminal title sequence, a NUL and a byte-order mark inside a field: shown escaped.
    {"escape.csv", "x,y\n1,\x1b]0;t\x07\0z\n"s},
    {"bom_inside.csv",
     "x,y\n1,\xef\xbb\xbf"
     "2\n"},
    {"notimage.png", "this is not a PNG\n"},
    // A PNG header declaring 16384 x 16384 grey pixels, then 12 bytes of image data and no IEND:
    // libpng allocated the rows (2.7 GB) and ran for seconds before finding the data short.
    {"declares.png",
     "\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\0\x40\0\0\0\x40\0\x08\0\0\0\0\0\0\0\0"
     "\0\0\0\x0cIDATx\x9c\x63\x60\x18\x05\xa3\x60\x14\x0c\x77\0\0\0\0\0"s},
    {"sparse.csv", ""},  // filled below: 100 points in [0, 10)^2
};

std::vector<Case> bad_options() {
  const std::string big = "1000000x1000000";
  return {
      // --radius
      {G, {"--radius", "-1"}, 2, "--radius"},
      {G, {"--radius", "0"}, 2, "--radius"},
      {G, {"--radius", "nan"}, 2, "--radius"},
      {G, {"--radius", "inf"}, 2, "--radius"},
      {G, {"--radius", ""}, 2, "--radius"},
      {G, {"--radius", "four"}, 2, "--radius"},
      {G, {"--radius", "4px"}, 2, "--radius"},
      {G, {"--radius", "1e-320"}, 2, "--max-memory"},
      {G, {"--radius", "1e308"}, 2, "--tile"},  // every extent must exceed 2R
      {G, {"--tile", "8", "--radius", "4"}, 2, "--tile: x extent"},
      {G, {"--tile", "64x8", "--radius", "4"}, 2, "--tile: y extent"},
      {G, {"--tile", "64x64x8", "--radius", "4"}, 2, "--tile: z extent"},
      // --tile
      {G, {"--tile", "0"}, 2, "--tile"},
      {G, {"--tile", "-5"}, 2, "--tile"},
      {G, {"--tile", "nan"}, 2, "--tile"},
      {G, {"--tile", "inf"}, 2, "--tile"},
      {G, {"--tile", ""}, 2, "--tile"},
      {G, {"--tile", "10x"}, 2, "--tile"},
      {G, {"--tile", "x10"}, 2, "--tile"},
      {G, {"--tile", "1x2x3x4"}, 2, "--tile"},
      {G, {"--tile", "10,10"}, 2, "--tile"},
      {G, {"--tile", "1e308"}, 2, "--max-memory: sampling needs more than 1e300 bytes"},
      {G, {"--tile", big, "--radius", "0.001"}, 2, "--max-memory: sampling needs about 39 EiB"},
      {G, {"--tile", "100000", "--radius", "1"}, 2, "over the limit of 8.0 GiB"},
      {G,
       {"--tile", "2000", "--radius", "1", "--max-memory", "16M"},
       2,
       "over the limit of 16 MiB"},
      {G, {"--tile", "70000", "--radius", "4", "-o", "@/m.png"}, 2, "--tile"},
      {G, {"--tile", "100.5", "-o", "@/m.png"}, 2, "--tile"},
      {G,
       {"--tile", "30000", "--mask", "threshold", "-o", "@/m.png"},
       2,
       "--max-memory: the job needs about 13 GiB while writing"},
      {G,
       {"--tile", "20000", "--mask", "distance", "--channels", "4", "-o", "@/m.exr"},
       2,
       "--max-memory: the job needs about"},
      // --count and --time
      {G, {"--count", "1e18"}, 2, "--count: 1000000000000000000 points cannot fit"},
      {G, {"--tile", big, "--radius", "0.001", "--count", "1e18"}, 2, "--max-memory"},
      {G, {"--count", "0"}, 2, "--count"},
      {G, {"--count", "-3"}, 2, "--count"},
      {G, {"--count", "1.5"}, 2, "--count"},
      {G, {"--count", "1e30"}, 2, "--count"},
      {G, {"--count", "many"}, 2, "--count"},
      {G, {"--count", ""}, 2, "--count"},
      {G, {"--time", "-1"}, 2, "--time"},
      {G, {"--time", "nan"}, 2, "--time"},
      {G, {"--time", "inf"}, 2, "--time"},
      {G, {"--time", "soon"}, 2, "--time"},
      {G, {"--time", "1", "--count", "5"}, 2, "--time"},
      // --dim, --seed, --boundary
      {G, {"--dim", "4"}, 2, "--dim"},
      {G, {"--dim", "three"}, 2, "--dim"},
      {G, {"--dim", "2", "--tile", "8x8x8", "--radius", "2"}, 2, "--dim"},
      {G, {"--dim", "3", "--tile", "8x8", "--radius", "2"}, 2, "--tile"},
      {G, {"--seed", "-1"}, 2, "--seed"},
      {G, {"--seed", "18446744073709551616"}, 2, "--seed"},
      {G, {"--seed", "0x1g"}, 2, "--seed"},
      {G, {"--seed", "0x10000000000000000"}, 2, "--seed"},
      {G, {"--boundary", "toroidal"}, 2, "--boundary"},
      {G, {"--boundary", ""}, 2, "--boundary"},
      // outputs
      {G, {"-o", "@/p.xyz"}, 2, "-o"},
      {G, {"-o", ""}, 2, "-o"},
      {G, {"-o"}, 2, "-o"},
      {G, {"-o", "@/p.csv", "-o", "@/p.csv"}, 2, "-o: '@/p.csv' is written twice"},
      {G,
       {"-o", "@/p.csv", "-o", "@/./p.csv"},
       2,
       "-o: '@/./p.csv' is written twice (as '@/p.csv')"},
      {G, {"-o", "@/m.png", "-o", "@/sub/../m.png"}, 2, "-o: '@/sub/../m.png' is written twice"},
      {G, {"--tile", "16x16x8", "--radius", "2", "-o", "@/v.png"}, 2, "-o"},
      {G, {"--tile", "16", "--radius", "2", "-o", "@/v_%d.png"}, 2, "-o"},
      {G, {"--tile", "16x16x8", "--radius", "2", "-o", "@/v_%s.png"}, 2, "-o"},
      {G, {"--tile", "16x16x8", "--radius", "2", "-o", "@/v_%d_%d.png"}, 2, "-o"},
      {G,
       {"--tile", "16x16x8", "--radius", "2", "-o", "@/v_%d_%.png"},
       2,
       "-o: '@/v_%d_%.png': '%' must start a slice counter such as %d or %03d; write %% for a "
       "literal %"},
      // A '%' in a directory is literal: this name has no counter.
      {G,
       {"--tile", "16x16x8", "--radius", "2", "-o", "@/%d/v.png"},
       2,
       "-o: '@/%d/v.png': a 3D pattern needs a slice counter"},
      {G, {"--type", "double", "-o", "@/m.exr"}, 2, "--type"},
      {G, {"--type", "uint32", "-o", "@/m.png"}, 2, "--type"},
      {G, {"--mask", "blue"}, 2, "--mask"},
      {G, {"--channels", "0"}, 2, "--channels"},
      {G, {"--channels", "5"}, 2, "--channels"},
      {G, {"--channels", "two"}, 2, "--channels"},
      {G, {"--channels", "4.0"}, 2, "--channels: '4.0' is not an integer"},
      {G, {"--layout", "atlas", "-o", "@/m.png"}, 2, "--layout"},
      {G, {"--layout", "grid"}, 2, "--layout"},
      // standard output (-o -) takes text point lists, and only it takes --format
      {G, {"-o", "-", "--format", "ply"}, 2, "--format"},
      {G, {"-o", "-", "--format", ""}, 2, "--format"},
      {G, {"-o", "@/p.csv", "--format", "txt"}, 2, "--format: applies to -o -"},
      {G, {"--format", "csv"}, 2, "--format: applies to -o -"},
      {G, {"-o", "-", "--json"}, 2, "--json: cannot be combined with -o -"},
      {G, {"-o", "-", "-o", "-"}, 2, "-o: '-' is written twice"},
      {G, {"-o", "-", "--mask", "threshold"}, 2, "--mask"},
      // --max-memory
      {G, {"--max-memory", "0"}, 2, "--max-memory"},
      {G, {"--max-memory", "-1G"}, 2, "--max-memory"},
      {G, {"--max-memory", "8Q"}, 2, "--max-memory"},
      {G, {"--max-memory", "1e30"}, 2, "--max-memory"},
      {G, {"--max-memory", "nan"}, 2, "--max-memory"},
      {G, {"--max-memory", "inf"}, 2, "--max-memory"},
      {G, {"--max-memory", ""}, 2, "--max-memory"},
      {G, {"--max-memory", "G"}, 2, "--max-memory"},
      // threshold masks
      {G, {"--mask", "threshold", "--time", "1", "-o", "@/m.png"}, 2, "--mask threshold"},
      {G, {"--mask", "threshold", "--boundary", "bounded", "-o", "@/m.png"}, 2, "--mask threshold"},
      {G, {"--mask", "threshold", "--tile", "10.5", "-o", "@/m.png"}, 2, "--tile"},
      {G, {"--mask", "threshold", "--radius", "0.5", "-o", "@/m.png"}, 2, "--radius"},
      {G, {"--mask", "threshold", "-o", "@/p.csv"}, 2, "--mask"},
      {G, {"--mask", "threshold", "--tile", "16x16x8", "-o", "@/m.png"}, 2, "-o"},
      // flags and unknown arguments
      {G, {"--progress", "--no-progress"}, 2, "--progress"},
      {G, {"--progress", "--quiet"}, 2, "--progress"},
      {G, {"--frobnicate"}, 2, "--frobnicate"},
      {G, {"stray"}, 2, "stray"},
      {G, {"--tile"}, 2, "--tile"},
      // --input: options that cannot apply
      {G, {"--tile", "32", "--input", "@/ok.csv", "--time", "1", "-o", "@/m.png"}, 2, "--input"},
      {G,
       {"--tile", "32", "--input", "@/ok.csv", "--mask", "threshold", "-o", "@/m.png"},
       2,
       "--input"},
      {G,
       {"--tile", "32", "--input", "@/ok.csv", "--channels", "2", "-o", "@/m.png"},
       2,
       "--channels"},
      {G,
       {"--tile", "32", "--input", "@/ok.csv", "--radius", "-1", "-o", "@/m.png"},
       2,
       "--radius"},

      // pdsanalyze
      {A, {}, 2, "input"},
      {A, {"@/ok.csv", "--tile", "32", "--radius", "-1"}, 2, "--radius"},
      {A, {"@/ok.csv", "--tile", "32", "--radius", "nan"}, 2, "--radius"},
      {A, {"@/ok.csv", "--tile", "32", "--max-frequency", "0"}, 2, "--max-frequency"},
      {A, {"@/ok.csv", "--tile", "32", "--max-frequency", "1e9"}, 2, "--max-frequency"},
      {A, {"@/ok.csv", "--tile", "32", "--max-frequency", "inf"}, 2, "--max-frequency"},
      {A, {"@/ok.csv", "--tile", "32", "--spectrum", "slow"}, 2, "--spectrum"},
      {A, {"@/ok.csv", "--tile", "abc"}, 2, "--tile"},
      {A, {"@/ok.csv", "--tile", "0"}, 2, "--tile"},
      {A, {"@/ok.csv", "--tile", "-3"}, 2, "--tile"},
      {A, {"@/ok.csv", "--tile", "32x32x32"}, 2, "--tile"},
      {A, {"@/ok.csv", "--tile", "1e308"}, 2, "--tile"},
      {A, {"@/sparse.csv", "--tile", "1000"}, 2, "--tile: the points span only"},
      {A, {"@/ok.csv"}, 2, "give --tile"},
      {A, {"@/ok.csv", "--tile", "32", "--depth", "4"}, 2, "--depth"},
      {A, {"@/m.png", "--mask", "--tile", "32"}, 2, "--tile"},
      {A, {"@/m.png", "--mask", "--depth", "0"}, 2, "--depth"},
      {A, {"@/m.png", "--mask", "--levels", "0"}, 2, "--levels"},
      {A, {"@/m.png", "--mask", "--levels", "1.5"}, 2, "--levels"},
      {A, {"@/m.png", "--mask", "--levels", "a,b"}, 2, "--levels"},
      {A, {"@/m.png", "--mask", "--levels", ""}, 2, "--levels"},
      {A, {"@/ok.csv", "--frobnicate"}, 2, "--frobnicate"},
      {A, {"@/ok.csv", "", "-x"}, 2, "argument 2 is empty"},  // CLI11 looped forever on this
      {G, {"--tile", "32", "", "-x"}, 2, "-x"},
      {A, {"@/missing.png", "--mask"}, 1, "@/missing.png"},
      {A, {"@/dir.png", "--mask"}, 1, "@/dir.png: is a directory"},
      {A, {"@/notimage.png", "--mask"}, 1, "@/notimage.png"},
      // No counter: a literal name (a '%' that starts no counter is a '%'), here missing.
      {A, {"@/v_%s.png", "--mask"}, 1, "@/v_%s.png"},
      {A, {"@/v_%d_%s.png", "--mask"}, 2, "write %% for a literal %"},
      {A, {"@/ok.csv", "--tile", "32", "--max-memory", "8Q"}, 2, "--max-memory: '8Q' is not a"},
      {A, {"@/ok.csv", "--tile", "32", "--max-memory", "0"}, 2, "--max-memory: '0' is out of"},
      // 16 x 16 pixels, over the 16 that 1 KiB allows at 64 bytes a pixel: refused before decoding
      {A, {"@/m.png", "--mask", "--max-memory", "1K"}, 2, "more than the 16 an image may hold"},
      // 16384^2 pixels: over the default budget's 2^27, and data too short for them anyway.
      {A, {"@/declares.png", "--mask"}, 2, "16384x16384 pixels, more than the 134217728"},
      {A,
       {"@/declares.png", "--mask", "--max-memory", "32G"},
       1,
       "@/declares.png: PNG: 12 bytes of image data cannot hold the 256 MiB of pixels"},
      // Truncated: libtiff read the missing rows as zeros, and the mask was analysed as valid.
      {A, {"@/cut.tif", "--mask"}, 1, "@/cut.tif: TIFF: strip 3 (bytes "},
  };
}

// Each malformed file, through pdsgen --input (exit 2 but for unreadable files) and through
// pdsanalyze (which reads with the same parser): the message names the file and the line,
// vertex, row or header.
std::vector<Case> bad_files() {
  const std::vector<std::pair<std::string, std::string>> rows = {
      {"word.csv", "@/word.csv:3: not a number: 'foo'"},
      {"header.csv", "@/header.csv:1: expected the header x,y or x,y,z"},
      {"fields.csv", "@/fields.csv:3: expected 2 coordinates, found 3"},
      {"huge.csv", "@/huge.csv:2: '1e400' is beyond the range of a double"},
      {"empty_field.csv", "@/empty_field.csv:2: empty field"},
      {"one.txt", "@/one.txt:1: expected 2 or 3 coordinates, found 1"},
      {"four.txt", "@/four.txt:1: expected 2 or 3 coordinates, found 4"},
      {"junk.txt", "@/junk.txt:1: not a number"},
      {"junk.csv", "@/junk.csv:1:"},
      {"magic.ply", "@/magic.ply:1: not a PLY file"},
      {"no_end.ply", "@/no_end.ply:4: the header ends before end_header"},
      {"big_endian.ply", "@/big_endian.ply:2: unsupported PLY format 'binary_big_endian'"},
      {"no_format.ply", "@/no_format.ply:5: no format line"},
      {"list.ply", "@/list.ply:4: list properties are not supported"},
      {"type.ply", "@/type.ply:4: unknown property type 'quad'"},
      {"uchar.ply", "@/uchar.ply:4: coordinate 'x' must be float or double, not uchar"},
      {"no_y.ply", "@/no_y.ply:5: no 'y' vertex property"},
      {"count.ply", "@/count.ply:3: malformed element line"},
      {"declared.ply", "@/declared.ply: vertex 1: truncated"},
      {"body.ply", "@/body.ply: vertex 1: truncated"},
      {"ascii_short.ply", "@/ascii_short.ply:9: truncated"},
      {"ascii_word.ply", "@/ascii_word.ply:8: not a number: 'three'"},
      {"keyword.ply", "@/keyword.ply:3: unknown header keyword 'bogus'"},
      {"magic.npy", "@/magic.npy: header: not a .npy file"},
      {"version.npy", "@/version.npy: header: unsupported .npy version 9"},
      {"short_header.npy", "@/short_header.npy: header: truncated"},
      {"dtype.npy", "@/dtype.npy: header: dtype must be little-endian float64"},
      {"endian.npy", "@/endian.npy: header: dtype must be little-endian float64"},
      {"fortran.npy", "@/fortran.npy: header: Fortran-ordered arrays are not supported"},
      {"shape.npy", "@/shape.npy: header: shape (1, 4) is not (N, 2) or (N, 3)"},
      {"flat.npy", "@/flat.npy: header: shape (8,) is not (N, 2) or (N, 3)"},
      {"rows.npy", "@/rows.npy: row 1: truncated"},
      {"bad_shape.npy", "@/bad_shape.npy: header: malformed shape"},
      {"no_descr.npy", "@/no_descr.npy: header: no 'descr'"},
      {"points.xyz", "@/points.xyz: unknown point-list extension '.xyz'"},
      {"minus.ply", "@/minus.ply:3: malformed element line 'element vertex -1'"},
      {"twice.ply", "@/twice.ply:5: a second vertex property 'x'"},
      {"version.ply", "@/version.ply:2: unsupported PLY version '2.0'"},
      {"tile_dim.ply",
       "@/tile_dim.ply:3: the pdsgen:tile comment has 3 extents, the points are 2D"},
      {"descr_twice.npy", "@/descr_twice.npy: header: 'descr' appears twice"},
      {"escape.csv", "@/escape.csv:2: not a number: '\\x1b]0;t\\x07\\x00z'"},
      {"bom_inside.csv", "@/bom_inside.csv:2: not a number: '\\xef\\xbb\\xbf2'"},
  };
  std::vector<Case> cases;
  for (const auto& [file, message] : rows) {
    cases.push_back({G, {"--tile", "32", "--input", "@/" + file, "-o", "@/m.png"}, 2, message});
    cases.push_back({A, {"@/" + file, "--tile", "32"}, 2, message});
  }
  // Content that only pdsgen's tile check refuses (pdsanalyze wraps coordinates into the tile
  // and refuses non-finite ones without a line number).
  const std::vector<std::pair<std::string, std::string>> checked = {
      {"nan.csv", "@/nan.csv:3: coordinate x is not finite"},
      {"inf.txt", "@/inf.txt:2: coordinate x is not finite"},
      {"outside.csv", "@/outside.csv:3: x = 40 is outside the tile [0, 32)"},
      {"negative.csv", "@/negative.csv:2: x = -1 is outside the tile [0, 32)"},
      {"three_d.txt", "@/three_d.txt:1: the file holds 3D points, the tile is 2D"},
      {"nan.npy", "@/nan.npy: row 0: coordinate x is not finite"},
  };
  for (const auto& [file, message] : checked) {
    cases.push_back({G, {"--tile", "32", "--input", "@/" + file, "-o", "@/m.png"}, 2, message});
  }
  cases.push_back({A, {"@/nan.csv", "--tile", "32"}, 2, "not finite"});
  // Unreadable: a runtime failure (exit 1) naming the file.
  cases.push_back({G,
                   {"--tile", "32", "--input", "@/missing.csv", "-o", "@/m.png"},
                   1,
                   "@/missing.csv: cannot open"});
  cases.push_back({G, {"--tile", "32", "--input", "@/dir.csv", "-o", "@/m.png"}, 1, "@/dir.csv"});
  cases.push_back({A, {"@/missing.csv", "--tile", "32"}, 1, "@/missing.csv: cannot open"});
  // A 5 GiB file (sparse: it takes no disk), refused before a byte is read: by the job's
  // budget, by the point-list limit when the budget is raised, and by pdsanalyze.
  cases.push_back({G,
                   {"--tile", "32", "--input", "@/big.csv", "-o", "@/m.png"},
                   2,
                   "--max-memory: the job needs about 65 GiB while reading '@/big.csv'"});
  cases.push_back({G,
                   {"--tile", "32", "--input", "@/big.csv", "-o", "@/m.png", "--max-memory", "1T"},
                   2,
                   "--input: @/big.csv: larger than 4.0 GiB"});
  // pdsanalyze's budget bounds point lists too, a ninth of it: 8 GiB by default, 99 bytes read at
  // most 11 bytes of file (ok.csv holds 16).
  cases.push_back({A,
                   {"@/big.csv", "--tile", "32"},
                   1,
                   "@/big.csv: larger than 910 MiB, the most the memory budget allows"});
  cases.push_back({A,
                   {"@/big.csv", "--tile", "32", "--max-memory", "64G"},
                   1,
                   "@/big.csv: larger than 4.0 GiB, the most a point list may hold"});
  cases.push_back(
      {A,
       {"@/ok.csv", "--tile", "32", "--max-memory", "99"},
       1,
       "@/ok.csv: larger than 11 bytes, the most the memory budget allows (--max-memory)"});
  // A device (which never ends) and a FIFO without a writer (which would block the open forever)
  // are refused at once; streams come through standard input (tests/cli/cli_exit_codes.sh).
  for (const std::string file : {"zero.csv", "fifo.csv"}) {
    const std::string message = "@/" + file + ": not a regular file";
    cases.push_back({G, {"--tile", "32", "--input", "@/" + file, "-o", "@/m.png"}, 1, message});
    cases.push_back({A, {"@/" + file, "--tile", "32"}, 1, message});
  }
  return cases;
}

// --density and --radius-map: the map options and the map files (written by check_table).
std::vector<Case> bad_maps() {
  const std::string ok = "@/map_ok.png";
  return {
      {G,
       {"--density", ok, "--radius-map", ok},
       2,
       "--density: cannot be combined with --radius-map"},
      {G, {"--density", ""}, 2, "--density: needs a file name"},
      {G, {"--radius-max", "8"}, 2, "--radius-max: applies with --density or --radius-map only"},
      {G, {"--conflict", "sum"}, 2, "--conflict: applies with --density or --radius-map only"},
      {G, {"--map-depth", "4"}, 2, "--map-depth: applies with --density or --radius-map only"},
      {G, {"--density", ok, "--conflict", "min"}, 2, "--conflict: 'min' is not one of max|sum"},
      {G, {"--density", ok, "--radius-max", "2"}, 2, "--radius-max: 2 is below --radius 4"},
      {G, {"--density", ok, "--radius-max", "0"}, 2, "--radius-max: must be a finite number"},
      {G, {"--density", ok, "--radius-max", "-3"}, 2, "--radius-max: must be a finite number"},
      {G, {"--density", ok, "--radius-max", "nan"}, 2, "--radius-max"},
      {G, {"--density", ok, "--radius-max", "inf"}, 2, "--radius-max: must be a finite number"},
      {G, {"--radius-map", ok, "--radius-max", "0"}, 2, "--radius-max: must be a finite number"},
      {G, {"--density", ok, "--map-depth", "2"}, 2, "--map-depth: applies to 3D tiles only"},
      {G,
       {"--tile", "32x32x32", "--density", ok, "--map-depth", "0"},
       2,
       "--map-depth: Value 0 not in range"},
      {G,
       {"--tile", "32", "--input", "@/ok.csv", "--density", ok, "-o", "@/m.png"},
       2,
       "--density: cannot be combined with --input"},
      {G,
       {"--mask", "threshold", "--radius-map", ok, "-o", "@/m.png"},
       2,
       "--radius-map: cannot be combined with --mask threshold"},
      // A map of the wrong dimension.
      {G,
       {"--density", "@/s_%03d.png"},
       2,
       "--density: '@/s_%03d.png' names slices of a 3D map; a 2D tile takes one image"},
      {G, {"--tile", "32x32x32", "--radius", "3", "--density", ok}, 2, "a 3D tile needs a 3D map"},
      {G,
       {"--tile", "32x32x32", "--radius", "3", "--density", "@/s_%03d.png", "--map-depth", "2"},
       2,
       "--map-depth: '@/s_%03d.png' names slices"},
      {G, {"--density", "@/s_%d_%d.png"}, 2, "--density: '@/s_%d_%d.png'"},
      // Values.
      {G,
       {"--density", "@/map_neg.tif"},
       2,
       "--density: @/map_neg.tif: texel (2, 1) is -0.5: densities must be >= 0"},
      {G,
       {"--density", "@/map_nan.tif"},
       2,
       "--density: @/map_nan.tif: texel (3, 0) is nan: a map must be finite"},
      {G,
       {"--radius-map", "@/map_inf.tif"},
       2,
       "--radius-map: @/map_inf.tif: texel (0, 2) is inf: a map must be finite"},
      {G,
       {"--radius-map", "@/map_zero.png"},
       2,
       "--radius-map: @/map_zero.png: texel (0, 0) is 0: radii must be > 0"},
      {G,
       {"--radius-map", "@/map_neg.tif"},
       2,
       "--radius-map: @/map_neg.tif: texel (2, 1) is -0.5: radii must be > 0"},
      {G,
       {"--density", "@/map_zero.png"},
       2,
       "--density: @/map_zero.png: every texel is 0: no point could be placed"},
      // Sizes, checked before decoding: 16384^2 texels are over what 1 GiB allows.
      {G,
       {"--density", "@/declares.png", "--max-memory", "1G"},
       2,
       "--density: @/declares.png: the image declares 16384x16384 pixels, more than the"},
      // Unreadable files: exit 1, as for --input.
      {G, {"--density", "@/missing.png"}, 1, "--density: @/missing.png"},
      {G, {"--density", "@/dir.png"}, 1, "--density: @/dir.png: is a directory"},
      {G, {"--radius-map", "@/notimage.png"}, 1, "--radius-map: @/notimage.png"},
      {G, {"--density", "@/declares.png"}, 1, "--density: @/declares.png: PNG: 12 bytes"},
      {G,
       {"--tile", "32x32x32", "--radius", "3", "--density", ok, "--map-depth", "5"},
       1,
       "--density: @/map_ok.png: a 4x4 image is not an atlas of 5 slices"},
      {G,
       {"--tile", "32x32x32", "--radius", "3", "--density", "@/t_%03d.png"},
       1,
       "--density: @/t_%03d.png: no slice found"},
  };
}

std::string expand(std::string text, const std::string& dir) {
  for (std::size_t at = text.find('@'); at != std::string::npos; at = text.find('@', at)) {
    text.replace(at, 1, dir);
    at += dir.size();
  }
  return text;
}

struct Outcome {
  int exit = 0;
  std::string out, err;
};

Outcome run(Tool tool, const std::vector<std::string>& args) {
  if (tool == G) {
    const pdsgen::test::CliResult r = pdsgen::test::run_cli(args);
    return {static_cast<int>(r.exit), r.out, r.err};
  }
  std::vector<const char*> argv{"pdsanalyze"};
  for (const std::string& arg : args) argv.push_back(arg.c_str());
  pdsgen::analyze::Options options;
  std::ostringstream out, err;
  Outcome outcome;
  const auto parsed = pdsgen::analyze::parse_command_line(static_cast<int>(argv.size()),
                                                          argv.data(), options, out, err);
  outcome.exit = static_cast<int>(parsed ? *parsed : pdsgen::analyze::run(options, out, err));
  outcome.out = out.str();
  outcome.err = err.str();
  return outcome;
}

void check_table(const std::vector<Case>& cases) {
  TempDir dir;
  for (const auto& [name, content] : kFiles) pdsgen::test::write_file(dir / name, content);
  std::string sparse = "x,y\n";
  for (int i = 0; i < 100; ++i)
    sparse += std::to_string(i % 10) + "," + std::to_string(i / 10) + "\n";
  pdsgen::test::write_file(dir / "sparse.csv", sparse);
  REQUIRE(std::system(("mkdir " + dir / "dir.csv" + " " + dir / "dir.png").c_str()) == 0);
  pdsgen::test::write_file(dir / "big.csv", "x,y\n");
  REQUIRE(::truncate((dir / "big.csv").c_str(), std::int64_t{5} << 30) == 0);
  REQUIRE(::symlink("/dev/zero", (dir / "zero.csv").c_str()) == 0);
  REQUIRE(::mkfifo((dir / "fifo.csv").c_str(), 0600) == 0);
  // A small valid mask for the pdsanalyze mask rows.
  REQUIRE(
      pdsgen::test::run_cli({"--tile", "16", "--mask", "threshold", "-o", dir / "m.png"}).exit ==
      pdsgen::cli::ExitCode::success);
  REQUIRE(pdsgen::test::run_cli({"--tile", "256", "--mask", "threshold", "-o", dir / "full.tif"})
              .exit == pdsgen::cli::ExitCode::success);
  pdsgen::test::write_file(dir / "cut.tif",
                           pdsgen::test::read_file(dir / "full.tif").substr(0, 60000));
  // Maps of 4 x 4 texels for the --density and --radius-map rows (float ones as TIFF: reading an
  // OpenEXR file allocates 64 MiB in OpenImageIO, image_decoder.cpp).
  const auto map = [&](const std::string& name, std::uint64_t levels, double fill,
                       std::size_t at = 0, double value = 0) {
    pdsgen::analyze::Mask m;
    m.size = {4, 4, 1};
    m.levels = levels;
    m.values.assign(16, fill);
    if (at > 0) m.values[at] = value;
    pdsgen::analyze::write_mask(dir / name, m);
  };
  map("map_ok.png", 256, 255);
  map("map_zero.png", 256, 0);
  map("map_neg.tif", 0, 1, 4 * 1 + 2, -0.5);
  map("map_nan.tif", 0, 1, 3, NAN);
  map("map_inf.tif", 0, 1, 4 * 2, INFINITY);
  map("s_000.png", 256, 255);
  const std::vector<std::string> before = dir.list();

  for (const Case& c : cases) {
    std::vector<std::string> args;
    std::string shown = c.tool == G ? "pdsgen" : "pdsanalyze";
    for (const std::string& arg : c.args) {
      args.push_back(expand(arg, dir.path()));
      shown += " '" + arg + "'";
    }
    INFO(shown);
    pdsgen::test::reset_heap_peak();
    const std::size_t live = pdsgen::test::heap_live();
    const auto start = std::chrono::steady_clock::now();
    const Outcome o = run(c.tool, args);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    INFO("stderr: " << o.err);
    CHECK(o.exit == c.exit);
    CHECK(o.out.empty());
    CHECK(pdsgen::test::count_lines(o.err) == 1);
    CHECK(o.err.rfind(c.tool == G ? "pdsgen: " : "pdsanalyze: ", 0) == 0);
    CHECK_THAT(o.err, Catch::Contains(expand(c.names, dir.path())));
    CHECK(dir.list() == before);
    // Generous for a loaded 2-core machine; the refusals themselves take microseconds. Not
    // under a sanitizer (tests/CMakeLists.txt).
    if (PDSGEN_TIME_BOUNDS) CHECK(seconds < 0.5);
    // Argument parsing and error text need kilobytes; a few MiB would mean a buffer sized
    // from the request.
    CHECK(pdsgen::test::heap_peak() - live < (std::size_t{4} << 20));
  }
}

}  // namespace

TEST_CASE("bad option values and combinations: exit 2, one line naming the option") {
  const std::vector<Case> cases = bad_options();
  CHECK(cases.size() >= 100);
  check_table(cases);
}

TEST_CASE("bad maps and map options: one line naming the option, exit 2 (1 when unreadable)") {
  const std::vector<Case> cases = bad_maps();
  CHECK(cases.size() >= 30);
  check_table(cases);
}

TEST_CASE("malformed input files: one line naming the file and the line, vertex or row") {
  const std::vector<Case> cases = bad_files();
  CHECK(cases.size() >= 70);
  check_table(cases);
}
