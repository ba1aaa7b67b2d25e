// read_segmentation() and mesh_segmentation(): every segmentation format on
// small generated files (.npy C/Fortran order, dtypes and header versions;
// .spn; raw; NRRD raw/gzip/ascii, attached and detached; .vti ascii, base64,
// zlib-compressed base64, appended raw, point data; .tesr), the failures
// (wrong dimensions, unsupported dtype, truncated data, labels outside the
// int range, absurd sizes refused before allocating), and the voxel mesh.

#include <hexflow/IO/read_segmentation.h>
#include <hexflow/IO/write_hex_mesh.h>
#include <hexflow/mesh_segmentation.h>

#include <catch2/catch.hpp>

#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

using namespace hexflow;
namespace fs = std::filesystem;

namespace {

struct Seg_temp {
  fs::path path;
  Seg_temp() {
    path = fs::temp_directory_path() / ("hexflow_test_seg_" + std::to_string(::getpid()));
    fs::create_directories(path);
  }
  ~Seg_temp() { std::error_code ec; fs::remove_all(path, ec); }
};
const Seg_temp& seg_temp() { static Seg_temp t; return t; }
std::string tmp(const std::string& name) { return (seg_temp().path / name).string(); }
void write_bytes(const std::string& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary) << bytes;
}

/// A 3 x 2 x 2 image with label(i, j, k) = i + 10 j + 100 k (x fastest).
const int NX = 3, NY = 2, NZ = 2;
int label(int i, int j, int k) { return i + 10 * j + 100 * k; }
std::vector<int> expected_labels() {
  std::vector<int> v;
  for (int k = 0; k < NZ; ++k) for (int j = 0; j < NY; ++j) for (int i = 0; i < NX; ++i) v.push_back(label(i, j, k));
  return v;
}
template <class T>
std::string pack(const std::vector<T>& v, bool big = false) {
  std::string s(v.size() * sizeof(T), '\0');
  for (std::size_t i = 0; i < v.size(); ++i) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v[i], sizeof(T));
    for (std::size_t c = 0; c < sizeof(T); ++c) s[i * sizeof(T) + c] = static_cast<char>(big ? b[sizeof(T) - 1 - c] : b[c]);
  }
  return s;
}
/// Values in x-fastest (Fortran) or [x][y][z] C order.
template <class T>
std::vector<T> values(bool c_order) {
  std::vector<T> v;
  if (c_order) { for (int i = 0; i < NX; ++i) for (int j = 0; j < NY; ++j) for (int k = 0; k < NZ; ++k) v.push_back(static_cast<T>(label(i, j, k))); }
  else for (int x : expected_labels()) v.push_back(static_cast<T>(x));
  return v;
}
std::string npy(const std::string& descr, bool fortran, const std::string& data, int version = 1,
                const std::string& shape = "(3, 2, 2)") {
  std::string h = "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") + ", 'shape': " + shape + ", }";
  const std::size_t pre = version == 1 ? 10 : 12;
  while ((pre + h.size() + 1) % 64 != 0) h += ' ';
  h += '\n';
  std::string s = "\x93NUMPY";
  s += static_cast<char>(version);
  s += '\0';
  const std::uint32_t n = static_cast<std::uint32_t>(h.size());
  s += static_cast<char>(n & 0xff);
  s += static_cast<char>((n >> 8) & 0xff);
  if (version != 1) { s += static_cast<char>((n >> 16) & 0xff); s += static_cast<char>(n >> 24); }
  return s + h + data;
}
Label_image read_ok(const std::string& file, const Segmentation_options& o = Segmentation_options()) {
  Label_image im;
  const IO_report r = read_segmentation(file, im, o);
  INFO(r.message);
  REQUIRE(r.ok());
  return im;
}
std::string read_error(const std::string& file, const Segmentation_options& o = Segmentation_options()) {
  Label_image im;
  const IO_report r = read_segmentation(file, im, o);
  REQUIRE_FALSE(r.ok());
  CHECK(im.labels.empty());
  return r.message;
}
void check_image(const Label_image& im) {
  CHECK(im.nx == NX);
  CHECK(im.ny == NY);
  CHECK(im.nz == NZ);
  CHECK(im.labels == expected_labels());
}
std::string zlib_compress(const std::string& in, bool gzip) {
  z_stream zs;
  std::memset(&zs, 0, sizeof zs);
  deflateInit2(&zs, 6, Z_DEFLATED, gzip ? 31 : 15, 8, Z_DEFAULT_STRATEGY);
  std::string out(in.size() + 128, '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  zs.avail_in = static_cast<uInt>(in.size());
  zs.next_out = reinterpret_cast<Bytef*>(&out[0]);
  zs.avail_out = static_cast<uInt>(out.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}
std::string b64(const std::string& s) {
  const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string o;
  for (std::size_t i = 0; i < s.size(); i += 3) {
    const unsigned char b0 = static_cast<unsigned char>(s[i]);
    const unsigned char b1 = i + 1 < s.size() ? static_cast<unsigned char>(s[i + 1]) : 0;
    const unsigned char b2 = i + 2 < s.size() ? static_cast<unsigned char>(s[i + 2]) : 0;
    const std::uint32_t v = (std::uint32_t(b0) << 16) | (std::uint32_t(b1) << 8) | b2;
    o += a[(v >> 18) & 63];
    o += a[(v >> 12) & 63];
    o += i + 1 < s.size() ? a[(v >> 6) & 63] : '=';
    o += i + 2 < s.size() ? a[v & 63] : '=';
  }
  return o;
}
std::string vti(const std::string& attrs, const std::string& array, const std::string& appended = "",
                const char* section = "CellData", const char* extent = "0 3 0 2 0 2") {
  return std::string("<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"0.1\" byte_order=\"LittleEndian\"") +
         attrs + ">\n<ImageData WholeExtent=\"" + extent + "\" Origin=\"1 2 3\" Spacing=\"0.5 0.5 2\">\n<Piece Extent=\"" +
         extent + "\">\n<" + section + ">\n" + array + "\n</" + section + ">\n</Piece>\n</ImageData>\n" + appended +
         "</VTKFile>\n";
}

} // namespace

TEST_CASE("npy: integer dtypes, C and Fortran order, header versions 1 and 2", "[segmentation][npy]") {
  for (bool c_order : {true, false}) {
    write_bytes(tmp("u1.npy"), npy("|u1", !c_order, pack(values<std::uint8_t>(c_order))));
    check_image(read_ok(tmp("u1.npy")));
    write_bytes(tmp("i2.npy"), npy("<i2", !c_order, pack(values<std::int16_t>(c_order))));
    check_image(read_ok(tmp("i2.npy")));
    write_bytes(tmp("i2be.npy"), npy(">i2", !c_order, pack(values<std::int16_t>(c_order), true)));
    check_image(read_ok(tmp("i2be.npy")));
    write_bytes(tmp("u4.npy"), npy("<u4", !c_order, pack(values<std::uint32_t>(c_order))));
    check_image(read_ok(tmp("u4.npy")));
    write_bytes(tmp("i4.npy"), npy("<i4", !c_order, pack(values<std::int32_t>(c_order))));
    check_image(read_ok(tmp("i4.npy")));
    write_bytes(tmp("i8v2.npy"), npy("<i8", !c_order, pack(values<std::int64_t>(c_order)), 2));
    check_image(read_ok(tmp("i8v2.npy")));
    write_bytes(tmp("u8be.npy"), npy(">u8", !c_order, pack(values<std::uint64_t>(c_order), true)));
    check_image(read_ok(tmp("u8be.npy")));
  }
  // negative labels survive
  std::vector<std::int8_t> neg(12, -3);
  write_bytes(tmp("neg.npy"), npy("|i1", false, pack(neg)));
  CHECK(read_ok(tmp("neg.npy")).labels == std::vector<int>(12, -3));
}

TEST_CASE("npy: failures are refused with a clear message", "[segmentation][npy][errors]") {
  write_bytes(tmp("f4.npy"), npy("<f4", false, pack(std::vector<float>(12, 1.f))));
  CHECK_THAT(read_error(tmp("f4.npy")), Catch::Contains("unsupported .npy dtype '<f4'"));
  write_bytes(tmp("short.npy"), npy("<i2", false, pack(std::vector<std::int16_t>(11, 1))));
  CHECK_THAT(read_error(tmp("short.npy")), Catch::Contains("truncated data"));
  write_bytes(tmp("long.npy"), npy("|u1", false, std::string(13, '\1')));
  CHECK_THAT(read_error(tmp("long.npy")), Catch::Contains("wrong shape for the data size"));
  std::vector<std::int64_t> big(12, 1);
  big[5] = std::int64_t(1) << 40;
  write_bytes(tmp("big.npy"), npy("<i8", true, pack(big)));
  const std::string m = read_error(tmp("big.npy"));
  CHECK_THAT(m, Catch::Contains("outside the int range"));
  CHECK_THAT(m, Catch::Contains("voxel 5"));
  write_bytes(tmp("huge.npy"), npy("|u1", false, "x", 1, "(10000, 10000, 10000)"));
  CHECK_THAT(read_error(tmp("huge.npy")), Catch::Contains("more voxels than the limit"));
  write_bytes(tmp("bad.npy"), "not numpy at all");
  CHECK_THAT(read_error(tmp("bad.npy")), Catch::Contains("not a NumPy"));
}

TEST_CASE("spn and raw: dimensions from the caller, x fastest", "[segmentation][spn][raw]") {
  std::string text;
  for (int v : expected_labels()) text += std::to_string(v) + "\n";
  write_bytes(tmp("a.spn"), text);
  Segmentation_options o;
  o.dims = {{NX, NY, NZ}};
  check_image(read_ok(tmp("a.spn"), o));
  CHECK_THAT(read_error(tmp("a.spn")), Catch::Contains("need their dimensions"));
  Segmentation_options wrong = o;
  wrong.dims = {{4, 2, 2}};
  CHECK_THAT(read_error(tmp("a.spn"), wrong), Catch::Contains("only 12 labels, 16 expected"));
  wrong.dims = {{2, 2, 2}};
  CHECK_THAT(read_error(tmp("a.spn"), wrong), Catch::Contains("a.spn:9: more labels than the 8"));
  write_bytes(tmp("bad.spn"), "1\n2\nx\n");
  wrong.dims = {{3, 1, 1}};
  CHECK_THAT(read_error(tmp("bad.spn"), wrong), Catch::Contains("bad.spn:3: expected an integer label"));
  write_bytes(tmp("big.spn"), "1\n99999999999\n3\n");
  CHECK_THAT(read_error(tmp("big.spn"), wrong), Catch::Contains("big.spn:2: label 99999999999 is outside the int range"));

  write_bytes(tmp("a.raw"), pack(values<std::uint16_t>(false), true));
  Segmentation_options r = o;
  r.dtype = "uint16be";
  check_image(read_ok(tmp("a.raw"), r));
  r.dtype = ">u2";
  check_image(read_ok(tmp("a.raw"), r));
  r.dtype = "uint8";
  CHECK_THAT(read_error(tmp("a.raw"), r), Catch::Contains("wrong dimensions for the data size"));
  r.dtype = "uint32";
  CHECK_THAT(read_error(tmp("a.raw"), r), Catch::Contains("truncated data"));
  r.dtype = "complex64";
  CHECK_THAT(read_error(tmp("a.raw"), r), Catch::Contains("unsupported raw dtype 'complex64'"));
  r.dtype = "uint8";
  r.dims = {{1000000, 1000000, 1000000}};  // 10^18 voxels: refused before reading anything
  CHECK_THAT(read_error(tmp("a.raw"), r), Catch::Contains("more voxels than the limit"));
}

TEST_CASE("NRRD: raw, gzip and ascii, attached and detached, spacing and origin", "[segmentation][nrrd]") {
  const std::string header = "NRRD0004\n# a comment\ntype: short\ndimension: 3\nsizes: 3 2 2\nendian: big\n"
                             "space dimension: 3\nspace directions: (0.5,0,0) (0,0.5,0) (0,0,2)\n"
                             "space origin: (1.25,2.25,4)\nkey:=value\n";
  const std::string data = pack(values<std::int16_t>(false), true);
  write_bytes(tmp("a.nrrd"), header + "encoding: raw\n\n" + data);
  Label_image im = read_ok(tmp("a.nrrd"));
  check_image(im);
  CHECK(im.voxel_size == Point_3d{{0.5, 0.5, 2}});
  CHECK(im.origin == Point_3d{{1, 2, 3}});
  write_bytes(tmp("g.nrrd"), header + "encoding: gzip\n\n" + zlib_compress(data, true));
  check_image(read_ok(tmp("g.nrrd")));
  std::string text;
  for (int v : expected_labels()) text += std::to_string(v) + " ";
  write_bytes(tmp("t.nrrd"), header + "encoding: ascii\n\n" + text + "\n");
  check_image(read_ok(tmp("t.nrrd")));
  write_bytes(tmp("d.raw.gz"), zlib_compress(data, true));
  write_bytes(tmp("d.nhdr"), header + "encoding: gzip\ndata file: d.raw.gz\n");
  check_image(read_ok(tmp("d.nhdr")));
  // failures
  write_bytes(tmp("short.nrrd"), header + "encoding: raw\n\n" + data.substr(0, 20));
  CHECK_THAT(read_error(tmp("short.nrrd")), Catch::Contains("truncated data"));
  write_bytes(tmp("gshort.nrrd"), header + "encoding: gzip\n\n" + zlib_compress(data.substr(0, 20), true));
  CHECK_THAT(read_error(tmp("gshort.nrrd")), Catch::Contains("truncated compressed data"));
  write_bytes(tmp("float.nrrd"), "NRRD0004\ntype: float\ndimension: 3\nsizes: 3 2 2\nencoding: raw\n\n" + std::string(48, '\0'));
  CHECK_THAT(read_error(tmp("float.nrrd")), Catch::Contains("unsupported NRRD type 'float'"));
  write_bytes(tmp("huge.nrrd"), "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 10000 10000 10000\nencoding: raw\n\nxx");
  CHECK_THAT(read_error(tmp("huge.nrrd")), Catch::Contains("huge.nrrd:4: the image 10000 x 10000 x 10000 has more voxels than the limit"));
}

TEST_CASE("vti: ascii, base64, zlib base64, appended raw, cell and point data", "[segmentation][vti]") {
  std::string ascii;
  for (int v : expected_labels()) ascii += std::to_string(v) + " ";
  write_bytes(tmp("a.vti"), vti("", "<DataArray type=\"Int32\" Name=\"material\" format=\"ascii\">" + ascii + "</DataArray>"));
  Label_image im = read_ok(tmp("a.vti"));
  check_image(im);
  CHECK(im.voxel_size == Point_3d{{0.5, 0.5, 2}});
  CHECK(im.origin == Point_3d{{1, 2, 3}});
  const std::string data = pack(values<std::int64_t>(false));
  // base64, UInt32 header, header and data encoded together
  const std::string h32 = pack(std::vector<std::uint32_t>{static_cast<std::uint32_t>(data.size())});
  write_bytes(tmp("b.vti"), vti("", "<DataArray type=\"Int64\" Name=\"material\" format=\"binary\">" + b64(h32 + data) + "</DataArray>"));
  check_image(read_ok(tmp("b.vti")));
  // zlib-compressed base64 with UInt64 header, header and blocks encoded apart (as DAMASK writes)
  const std::string z = zlib_compress(data, false);
  const std::string zh = pack(std::vector<std::uint64_t>{1, data.size(), data.size(), z.size()});
  write_bytes(tmp("z.vti"), vti(" header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\"",
                                "<DataArray type=\"Int64\" Name=\"material\" format=\"binary\">" + b64(zh) + b64(z) + "</DataArray>"));
  check_image(read_ok(tmp("z.vti")));
  // appended raw, with another array first
  const std::string other = pack(std::vector<std::uint32_t>{4}) + std::string(4, '\0');
  write_bytes(tmp("r.vti"), vti("", "<DataArray type=\"Float32\" Name=\"phase\" format=\"appended\" offset=\"0\"/>\n"
                                    "<DataArray type=\"Int64\" Name=\"grain\" format=\"appended\" offset=\"8\"/>",
                                "<AppendedData encoding=\"raw\">_" + other + h32 + data + "\n</AppendedData>\n"));
  check_image(read_ok(tmp("r.vti")));
  // point data: points become voxels centred on them
  write_bytes(tmp("p.vti"), vti("", "<DataArray type=\"Int32\" Name=\"material\" format=\"ascii\">" + ascii + "</DataArray>", "",
                                "PointData", "0 2 0 1 0 1"));
  im = read_ok(tmp("p.vti"));
  check_image(im);
  CHECK(im.origin == Point_3d{{0.75, 1.75, 2}});
  // failures
  write_bytes(tmp("few.vti"), vti("", "<DataArray type=\"Int32\" Name=\"material\" format=\"ascii\">1 2 3</DataArray>"));
  CHECK_THAT(read_error(tmp("few.vti")), Catch::Contains("12 values cannot fit"));
  write_bytes(tmp("trunc.vti"), vti("", "<DataArray type=\"Int64\" Name=\"material\" format=\"binary\">" + b64(h32 + data.substr(0, 40)) + "</DataArray>"));
  CHECK_THAT(read_error(tmp("trunc.vti")), Catch::Contains("truncated data"));
  write_bytes(tmp("type.vti"), vti("", "<DataArray type=\"Complex\" Name=\"material\" format=\"ascii\">1</DataArray>"));
  CHECK_THAT(read_error(tmp("type.vti")), Catch::Contains("unsupported type 'Complex'"));
  write_bytes(tmp("huge.vti"), vti("", "<DataArray type=\"Int32\" Name=\"material\" format=\"ascii\">1</DataArray>", "",
                                   "CellData", "0 100000 0 100000 0 100000"));
  CHECK_THAT(read_error(tmp("huge.vti")), Catch::Contains("more voxels than the limit"));
}

TEST_CASE("tesr: Neper raster", "[segmentation][tesr]") {
  std::string text = "***tesr\n **format\n   2.1\n **general\n   3\n   3 2 2\n   0.5 0.5 2\n **cell\n   1\n **data\n   ascii\n";
  for (int v : expected_labels()) text += std::to_string(v) + " ";
  write_bytes(tmp("a.tesr"), text + "\n***end\n");
  check_image(read_ok(tmp("a.tesr")));
}

TEST_CASE("mesh_segmentation: shared vertices, voids, downsampling, memory check", "[segmentation][mesh]") {
  Label_image im;
  im.nx = 4; im.ny = 3; im.nz = 2;
  im.voxel_size = {{1, 2, 3}};
  im.origin = {{10, 0, 0}};
  im.labels.assign(24, 1);
  im.labels[0] = 0;   // a void at a corner
  im.labels[5] = 7;
  Hex_mesh_data m;
  Segmentation_mesh_report r = mesh_segmentation(im, m);
  REQUIRE(r.ok());
  CHECK(r.hexes == 24);
  CHECK(r.vertices == 5 * 4 * 3);
  CHECK(m.points[0] == Point_3d{{10, 0, 0}});
  CHECK(m.points.back() == Point_3d{{14, 6, 6}});
  CHECK(r.materials == std::vector<std::pair<int, Index>>{{0, 1}, {1, 22}, {7, 1}});
  Segmentation_mesh_parameters p;
  p.remove = {0};
  r = mesh_segmentation(im, m, p);
  CHECK(r.hexes == 23);
  CHECK(r.vertices == 59);  // only the corner vertex disappears
  CHECK(r.removed_voxels == 1);
  CHECK(m.materials.size() == 23);
  // every hex positively oriented: corner 1 - corner 0 along +x etc.
  for (const Hex& h : m.hexes) {
    CHECK(m.points[static_cast<std::size_t>(h[1])][0] > m.points[static_cast<std::size_t>(h[0])][0]);
    CHECK(m.points[static_cast<std::size_t>(h[3])][1] > m.points[static_cast<std::size_t>(h[0])][1]);
    CHECK(m.points[static_cast<std::size_t>(h[4])][2] > m.points[static_cast<std::size_t>(h[0])][2]);
  }
  // downsampling by 2: majority vote
  p = Segmentation_mesh_parameters();
  p.downsample = 2;
  r = mesh_segmentation(im, m, p);
  REQUIRE(r.ok());
  CHECK(r.hexes == 2 * 2 * 1);
  CHECK(m.materials == std::vector<int>(4, 1));
  CHECK(m.points.back() == Point_3d{{14, 8, 6}});  // y: the partial block keeps its full size (2 x 2)
  // memory refused before allocation
  p = Segmentation_mesh_parameters();
  p.max_bytes = 1000;
  r = mesh_segmentation(im, m, p);
  CHECK(r.status == Status::invalid_input);
  CHECK_THAT(r.message, Catch::Contains("more than the limit"));
  CHECK(m.hexes.empty());
  im.labels.pop_back();
  CHECK_FALSE(mesh_segmentation(im, m).ok());
}
