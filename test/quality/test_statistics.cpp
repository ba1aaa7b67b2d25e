// Statistics (statistics.h): histogram bin boundaries as hexeval, totals
// and per-material values on a hand-made two-material mesh, JSON and text.

#include <hexflow/internal/hex_ordering.h>
#include <hexflow/internal/json_writer.h>
#include <hexflow/quality.h>
#include <hexflow/statistics.h>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

using namespace hexflow;
using Catch::Detail::Approx;

namespace {

const double inf = std::numeric_limits<double>::infinity();

// ---- A minimal strict JSON reader, to check that the output parses. ----
struct Json {
  enum Kind { null, boolean, number, string, array, object } kind = null;
  bool b = false;
  double num = 0;
  std::string str;
  std::vector<Json> items;
  std::vector<std::pair<std::string, Json>> members;

  const Json& operator[](const std::string& k) const {
    if (kind != object) throw std::runtime_error("not an object looking up " + k);
    for (const auto& m : members)
      if (m.first == k) return m.second;
    throw std::runtime_error("no key " + k);
  }
  const Json& operator[](std::size_t i) const { return items.at(i); }
  bool has(const std::string& k) const {
    for (const auto& m : members)
      if (m.first == k) return true;
    return false;
  }
};

class Json_reader {
public:
  explicit Json_reader(const std::string& s) : s_(s) {}
  Json parse() {
    Json v = value();
    ws();
    if (i_ != s_.size()) fail("trailing characters");
    return v;
  }

private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("JSON: " + what + " at " + std::to_string(i_));
  }
  void ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\t' || s_[i_] == '\r')) ++i_;
  }
  bool eat(char c) {
    ws();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!eat(c)) fail(std::string("expected ") + c);
  }
  void literal(const char* w) {
    for (const char* p = w; *p; ++p, ++i_)
      if (i_ >= s_.size() || s_[i_] != *p) fail("bad literal");
  }
  std::string text() {
    expect('"');
    std::string r;
    while (true) {
      if (i_ >= s_.size()) fail("unterminated string");
      const char c = s_[i_++];
      if (c == '"') return r;
      if (static_cast<unsigned char>(c) < 0x20) fail("raw control character");
      if (c != '\\') {
        r += c;
        continue;
      }
      if (i_ >= s_.size()) fail("bad escape");
      const char e = s_[i_++];
      switch (e) {
        case '"': r += '"'; break;
        case '\\': r += '\\'; break;
        case '/': r += '/'; break;
        case 'b': r += '\b'; break;
        case 'f': r += '\f'; break;
        case 'n': r += '\n'; break;
        case 'r': r += '\r'; break;
        case 't': r += '\t'; break;
        case 'u': {
          if (i_ + 4 > s_.size()) fail("bad \\u");
          const long code = std::strtol(s_.substr(i_, 4).c_str(), nullptr, 16);
          i_ += 4;
          if (code >= 0x80) fail("test reader only decodes ASCII \\u");
          r += static_cast<char>(code);
          break;
        }
        default: fail("bad escape");
      }
    }
  }
  Json value() {
    ws();
    if (i_ >= s_.size()) fail("unexpected end");
    Json v;
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      v.kind = Json::object;
      if (eat('}')) return v;
      do {
        ws();
        std::string k = text();
        expect(':');
        v.members.emplace_back(std::move(k), value());
      } while (eat(','));
      expect('}');
    } else if (c == '[') {
      ++i_;
      v.kind = Json::array;
      if (eat(']')) return v;
      do v.items.push_back(value());
      while (eat(','));
      expect(']');
    } else if (c == '"') {
      v.kind = Json::string;
      v.str = text();
    } else if (c == 't') {
      literal("true");
      v.kind = Json::boolean;
      v.b = true;
    } else if (c == 'f') {
      literal("false");
      v.kind = Json::boolean;
    } else if (c == 'n') {
      literal("null");
    } else {
      // JSON number grammar: -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?
      const std::size_t start = i_;
      if (s_[i_] == '-') ++i_;
      const auto digits = [&] {
        const std::size_t d = i_;
        while (i_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i_]))) ++i_;
        if (i_ == d) fail("digit expected");
      };
      if (i_ < s_.size() && s_[i_] == '0') ++i_;
      else digits();
      if (i_ < s_.size() && s_[i_] == '.') {
        ++i_;
        digits();
      }
      if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
        ++i_;
        if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
        digits();
      }
      v.kind = Json::number;
      v.num = std::strtod(s_.substr(start, i_ - start).c_str(), nullptr);
    }
    return v;
  }

  const std::string& s_;
  std::size_t i_ = 0;
};

Json parse_json(const std::string& s) { return Json_reader(s).parse(); }

// ---- The hand-made 2 x 1 x 1 two-material mesh. ----
// Vertices (i, j, k) -> i + 3 (j + 2 k), i in 0..2, j, k in 0..1, vertex
// (2,1,1) pulled to (3,1,1), plus one vertex used by no hex. Hex 0 = [0,1]^3,
// material 1; hex 1 = [1,2] x [0,1]^2 with the pulled vertex, material 2:
// its map is x = base + uvw (1,0,0), det J = 1 + vw, volume 1 + 1/4.
struct Two_material_mesh {
  Hex_mesh_data mesh;
  Boundary_data boundary;
};

Two_material_mesh two_material_mesh() {
  Two_material_mesh t;
  Hex_mesh_data& m = t.mesh;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) m.points.push_back({{double(i), double(j), double(k)}});
  m.points[2 + 3 * (1 + 2 * 1)] = {{3, 1, 1}};
  m.points.push_back({{10, 10, 10}});  // unused
  for (int h = 0; h < 2; ++h) {
    Hex hex;
    for (std::size_t c = 0; c < 8; ++c) {
      const auto& p = internal::corner_uvw[c];
      hex[c] = (h + p[0]) + 3 * (p[1] + 2 * p[2]);
    }
    m.hexes.push_back(hex);
    m.materials.push_back(h + 1);
  }
  // Boundary: each hex's faces (outward by the table) but the shared one;
  // the interface, oriented out of hex 0 (the lower material) into hex 1.
  // Patches: 0 = skin of material 1, 1 = skin of material 2, 2 = interface.
  Boundary_data& b = t.boundary;
  const int shared_face[2] = {3, 5};  // hex 0's +x face {1,2,6,5}; hex 1's -x face {3,0,4,7}
  for (int h = 0; h < 2; ++h)
    for (int f = 0; f < 6; ++f) {
      Boundary_quad q;
      for (std::size_t j = 0; j < 4; ++j) q.vertices[j] = m.hexes[h][internal::hex_faces[f][j]];
      q.hex = h;
      if (f == shared_face[h]) {
        if (h == 1) continue;
        q.other_hex = 1;
        q.patch = 2;
      } else {
        q.patch = h;
      }
      b.quads.push_back(q);
    }
  b.patches = {{1, -1, no_box_side, 5}, {2, -1, no_box_side, 5}, {1, 2, no_box_side, 1}};
  Curve loop;
  loop.vertices = {1, 4, 10, 7, 1};
  loop.closed = true;
  loop.patches = {0, 1, 2};
  b.curves = {loop};
  b.vertex_class.assign(m.points.size(), Vertex_class::fixed);
  for (Index v : {1, 4, 7, 10}) b.vertex_class[v] = Vertex_class::curve;
  b.vertex_class.back() = Vertex_class::interior;
  return t;
}

} // namespace

TEST_CASE("histogram: bin boundaries land where hexeval puts them", "[quality][statistics]") {
  const std::vector<double> edges = {0, 0.2, 0.6, 1.0};
  const double below_02 = std::nextafter(0.2, 0.0), below_06 = std::nextafter(0.6, 0.0);
  const std::vector<double> values = {-1.0, -1e-300, 0.0, below_02, 0.2, below_06, 0.6, 1.0, 1.0 + 1e-13,
                                      1.0 + 1e-11};
  const Histogram h = histogram(values, edges);
  CHECK(h.edges == edges);
  CHECK(h.negative == 2);
  REQUIRE(h.counts.size() == 3);
  CHECK(h.counts[0] == 2);  // 0 and the double just below 0.2
  CHECK(h.counts[1] == 2);  // 0.2 and the double just below 0.6
  CHECK(h.counts[2] == 3);  // 0.6, 1, 1 + 1e-13; 1 + 1e-11 is in no bin

  const Histogram fine = histogram({0.4, 0.8, std::nextafter(0.8, 0.0), 1.0}, {0, .2, .4, .6, .8, 1});
  CHECK(fine.counts == std::vector<std::size_t>{0, 0, 1, 1, 2});
  CHECK(fine.negative == 0);
  CHECK(histogram({}, edges).counts == std::vector<std::size_t>{0, 0, 0});
}

TEST_CASE("compute_statistics: a hand-made two-material mesh", "[quality][statistics]") {
  const Two_material_mesh t = two_material_mesh();
  REQUIRE(t.boundary.quads.size() == 11);
  const Mesh_statistics s = compute_statistics(t.mesh, t.boundary);

  CHECK(s.vertices == 12);  // the unused vertex is not counted
  CHECK(s.hexes == 2);
  CHECK(s.materials == std::vector<int>{1, 2});

  // Hex corners: hex 0 is ideal; hex 1 has det J = 1 + vw at its corners:
  // scaled Jacobian 1 at corners 0, 1, 3, 4, 7, 1/sqrt 2 at 2 and 5, 1/2 at 6.
  const double r = 1 / std::sqrt(2.0);
  CHECK(s.hex.corners == 16);
  CHECK(s.hex.min == Approx(0.5));
  CHECK(s.hex.max == Approx(1.0));
  CHECK(s.hex.mean == Approx((13.0 + 2 * r + 0.5) / 16));
  CHECK(s.hex.negative == 0);
  CHECK(s.hex.elements_with_negative_corner == 0);
  CHECK(s.hex.bins.edges == std::vector<double>{0, 0.2, 0.6, 1.0});
  CHECK(s.hex.bins.counts == std::vector<std::size_t>{0, 1, 15});
  CHECK(s.hex.fine_bins.counts == std::vector<std::size_t>{0, 0, 1, 2, 13});
  CHECK(s.hex.condition_min == Approx(1.0));
  CHECK(s.hex.condition_max > 1.0);
  CHECK(std::isfinite(s.hex.condition_max));

  CHECK(s.volume == Approx(2.25));
  CHECK(s.volume_by_material.at(1) == Approx(1.0));
  CHECK(s.volume_by_material.at(2) == Approx(1.25));

  // Boundary: 11 quads (10 on the skin, 1 interface), 44 corners.
  CHECK(s.boundary_quads == 11);
  CHECK(s.quad.corners == 44);
  // One inverted quad corner: at the pulled vertex (3,1,1) the patch normal is
  // the sum of the +x, +y, +z faces' area vectors (2,-1,-1) + (0,3,0) +
  // (0,0,3), i.e. (1,1,1)/sqrt 3; the +x face's corner there has
  // a = (-1,-1,0), b = (-1,0,-1), a x b = (1,-1,-1): -1/sqrt 3 / (sqrt 2 sqrt 2).
  CHECK(s.quad.negative == 1);
  CHECK(s.quad.elements_with_negative_corner == 1);
  CHECK(s.quad.min == Approx(-1 / (2 * std::sqrt(3.0))));
  CHECK(s.quad.bins.negative == 1);
  CHECK(s.quad.bins.edges == std::vector<double>{0, .2, .4, .6, .8, 1});
  CHECK(s.quad.condition_min == 0);  // not measured for quads
  CHECK(s.quad.condition_max == 0);
  // Areas: five unit squares on each side but three faces of hex 1 touch the
  // pulled vertex: +x face sqrt(6)/2, +y and +z faces 3/2.
  const double area2 = std::sqrt(6.0) / 2 + 1.5 + 1.5 + 1 + 1;
  CHECK(s.boundary_area == Approx(5 + 1 + area2));
  CHECK(s.patches == 3);
  CHECK(s.curves == 1);
  CHECK(s.fixed_vertices == 8);
  CHECK(s.curve_vertices == 4);
  CHECK(s.surface_vertices == 0);
  CHECK(s.interior_vertices == 1);

  REQUIRE(s.per_material.size() == 2);
  const Material_statistics& m1 = s.per_material[0];
  const Material_statistics& m2 = s.per_material[1];
  CHECK(m1.material == 1);
  CHECK(m2.material == 2);
  CHECK(m1.hexes == 1);
  CHECK(m2.hexes == 1);
  CHECK(m1.volume == Approx(1.0));
  CHECK(m2.volume == Approx(1.25));
  CHECK(m1.hex.corners == 8);
  CHECK(m1.hex.min == 1.0);
  CHECK(m1.hex.bins.counts == std::vector<std::size_t>{0, 0, 8});
  CHECK(m2.hex.min == Approx(0.5));
  CHECK(m2.hex.bins.counts == std::vector<std::size_t>{0, 1, 7});
  CHECK(m2.hex.mean == Approx((5.0 + 2 * r + 0.5) / 8));
  // The interface counts for both materials.
  CHECK(m1.boundary_quads == 6);
  CHECK(m2.boundary_quads == 6);
  CHECK(m1.quad.corners == 24);
  CHECK(m2.quad.corners == 24);
  CHECK(m1.quad.negative == 0);
  CHECK(m2.quad.negative == 1);
  CHECK(m1.quad.min == Approx(1 / std::sqrt(3.0)));  // a box corner: face normal . (-1,-1,-1)/sqrt 3
  CHECK(m1.boundary_area == Approx(6.0));
  CHECK(m2.boundary_area == Approx(area2 + 1));

  // Per-material quad statistics are those of their quads' corners.
  const std::vector<Quad_corners> qc = quad_corner_metrics(t.mesh.points, t.boundary.quads);
  std::vector<double> sj2;
  for (std::size_t i = 0; i < qc.size(); ++i)
    if (t.boundary.quads[i].hex == 1 || t.boundary.quads[i].other_hex == 1)
      sj2.insert(sj2.end(), qc[i].scaled_jacobian.begin(), qc[i].scaled_jacobian.end());
  REQUIRE(sj2.size() == 24);
  CHECK(m2.quad.min == Approx(*std::min_element(sj2.begin(), sj2.end())));
  CHECK(m2.quad.bins.counts == histogram(sj2, {0, .2, .4, .6, .8, 1}).counts);
}

TEST_CASE("compute_statistics: inverted and degenerate corners", "[quality][statistics]") {
  Two_material_mesh t = two_material_mesh();
  // Push vertex (1,1,1) of the interface through the far side: inverts corners.
  t.mesh.points[1 + 3 * (1 + 2 * 1)] = {{1.0, -0.5, 1.0}};
  const Mesh_statistics s = compute_statistics(t.mesh, t.boundary);
  CHECK(s.hex.negative > 0);
  CHECK(s.hex.bins.negative == s.hex.negative);
  CHECK(s.hex.fine_bins.negative == s.hex.negative);
  CHECK(s.hex.elements_with_negative_corner == 2);
  CHECK(s.hex.min < 0);
  CHECK(s.per_material[0].hex.elements_with_negative_corner == 1);

  // A collapsed edge: infinite condition at its ends, min over finite values.
  Two_material_mesh d = two_material_mesh();
  d.mesh.points[1] = d.mesh.points[0];  // edge (0,0,0)-(1,0,0) of hex 0
  const Mesh_statistics e = compute_statistics(d.mesh, d.boundary);
  CHECK(e.hex.condition_max == inf);
  CHECK(std::isfinite(e.hex.condition_min));
  CHECK(e.hex.min == -1.0);
  CHECK(e.hex.negative == 2);
}

TEST_CASE("Json_writer: structure, numbers, strings", "[quality][json]") {
  internal::Json_writer w(0);
  w.begin_object();
  w.member("a", 1).member("b", -2.5).member("big", std::size_t(18446744073709551615ull));
  w.member("third", 1.0 / 3).member("inf", inf).member("ninf", -inf);
  w.member("nan", std::numeric_limits<double>::quiet_NaN());
  w.member("s", "q\"b\\s\n\t\x01/é");
  w.key("empty").begin_array().end_array();
  w.key("eo").begin_object().end_object();
  w.key("list").array(std::vector<int>{3, 1, 2});
  w.member("t", true).key("n").null();
  w.end_object();
  REQUIRE(w.complete());
  const std::string& out = w.str();
  CHECK(out.find("\"a\":1,") != std::string::npos);
  CHECK(out.find("\"inf\":\"inf\"") != std::string::npos);
  CHECK(out.find("\"ninf\":\"-inf\"") != std::string::npos);
  CHECK(out.find("\"nan\":\"nan\"") != std::string::npos);
  CHECK(out.find("\\u0001") != std::string::npos);
  CHECK(out.find("\"empty\":[]") != std::string::npos);
  CHECK(out.find("\"list\":[3,1,2]") != std::string::npos);
  CHECK(out.find('\n') == std::string::npos);  // indent 0: one line

  const Json j = parse_json(out);
  CHECK(j["a"].num == 1);
  CHECK(j["b"].num == -2.5);
  CHECK(j["third"].num == 1.0 / 3);  // 17 significant digits read back exactly
  CHECK(j["big"].num == Approx(18446744073709551615.0));
  CHECK(j["s"].str == "q\"b\\s\n\t\x01/é");
  CHECK(j["empty"].items.empty());
  CHECK(j["eo"].kind == Json::object);
  CHECK(j["list"][2].num == 2);
  CHECK(j["t"].b);
  CHECK(j["n"].kind == Json::null);

  // Indented output parses to the same document.
  internal::Json_writer p(2);
  p.begin_array().value(0.1).begin_object().member("x", 1e-300).end_object().end_array();
  CHECK(p.str() == "[\n  0.10000000000000001,\n  {\n    \"x\": 1e-300\n  }\n]");
  const Json q = parse_json(p.str());
  CHECK(q[0].num == 0.1);
  CHECK(q[1]["x"].num == 1e-300);
}

TEST_CASE("to_json: the statistics document", "[quality][json]") {
  const Two_material_mesh t = two_material_mesh();
  const Mesh_statistics s = compute_statistics(t.mesh, t.boundary);
  const std::string text = to_json(s);
  const Json j = parse_json(text);

  CHECK(j["vertices"].num == 12);
  CHECK(j["hexes"].num == 2);
  REQUIRE(j["materials"].items.size() == 2);
  CHECK(j["materials"][1].num == 2);
  const Json& hex = j["hex"];
  CHECK(hex["corners"].num == 16);
  CHECK(hex["scaled_jacobian"]["min"].num == s.hex.min);  // exact round trip
  CHECK(hex["scaled_jacobian"]["max"].num == s.hex.max);
  CHECK(hex["scaled_jacobian"]["mean"].num == s.hex.mean);
  CHECK(hex["negative_corners"].num == 0);
  CHECK(hex["hexes_with_negative_corner"].num == 0);
  CHECK(hex["bins"]["negative"].num == 0);
  CHECK(hex["bins"]["0.0-0.2"].num == 0);
  CHECK(hex["bins"]["0.2-0.6"].num == 1);
  CHECK(hex["bins"]["0.6-1.0"].num == 15);
  CHECK(hex["fine_bins"]["0.8-1.0"].num == 13);
  CHECK(hex["condition"]["min"].num == s.hex.condition_min);
  CHECK(hex["condition"]["max"].num == s.hex.condition_max);
  const Json& quad = j["quad"];
  CHECK(quad["corners"].num == 44);
  CHECK(quad["negative_corners"].num == 1);
  CHECK(quad["quads_with_negative_corner"].num == 1);
  CHECK(quad["scaled_jacobian"]["min"].num == s.quad.min);
  for (const char* k : {"negative", "0.0-0.2", "0.2-0.4", "0.4-0.6", "0.6-0.8", "0.8-1.0"})
    CHECK(quad["bins"].has(k));
  CHECK(j["volume"].num == Approx(2.25));
  CHECK(j["volume_by_material"]["1"].num == Approx(1.0));
  CHECK(j["volume_by_material"]["2"].num == Approx(1.25));
  CHECK(j["boundary"]["quads"].num == 11);
  CHECK(j["boundary"]["patches"].num == 3);
  CHECK(j["boundary"]["curves"].num == 1);
  CHECK(j["boundary"]["fixed_vertices"].num == 8);
  CHECK(j["boundary"]["area"].num == s.boundary_area);
  CHECK(j["vertex_classes"]["fixed"].num == 8);
  CHECK(j["vertex_classes"]["curve"].num == 4);
  CHECK(j["vertex_classes"]["surface"].num == 0);
  CHECK(j["vertex_classes"]["interior"].num == 1);
  REQUIRE(j["per_material"].items.size() == 2);
  const Json& m2 = j["per_material"][1];
  CHECK(m2["material"].num == 2);
  CHECK(m2["hexes"].num == 1);
  CHECK(m2["volume"].num == Approx(1.25));
  CHECK(m2["hex"]["bins"]["0.2-0.6"].num == 1);
  CHECK(m2["hex"]["condition"].has("max"));
  CHECK(m2["boundary_quads"].num == 6);
  CHECK(m2["boundary_area"].num == s.per_material[1].boundary_area);
  CHECK(m2["quad"]["corners"].num == 24);
  CHECK(text.find("\"volume_by_material\": {") != std::string::npos);

  SECTION("infinite condition numbers are the string \"inf\"") {
    Two_material_mesh d = two_material_mesh();
    d.mesh.points[1] = d.mesh.points[0];
    const Json e = parse_json(to_json(compute_statistics(d.mesh, d.boundary), 0));
    CHECK(e["hex"]["condition"]["max"].str == "inf");
    CHECK(e["hex"]["bins"]["negative"].num == 2);
  }
}

TEST_CASE("to_text: Table 3 and Table 2 layouts", "[quality][text]") {
  const Two_material_mesh t = two_material_mesh();
  const std::string text = to_text(compute_statistics(t.mesh, t.boundary));
  INFO(text);
  CHECK(text.find("0.2-0.6") != std::string::npos);  // Table 3 columns
  CHECK(text.find("0.8-1.0") != std::string::npos);  // Table 2 columns
  CHECK(text.find("cond max") != std::string::npos);
  CHECK(text.find("material 1") != std::string::npos);
  CHECK(text.find("material 2") != std::string::npos);
  CHECK(text.find("0.5000") != std::string::npos);  // the worst hex corner
  CHECK(text.find("11 quads, 3 patches, 1 curves") != std::string::npos);
  CHECK(text.find("8 fixed, 4 curve, 0 surface, 1 interior") != std::string::npos);
}
