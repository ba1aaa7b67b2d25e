// Abaqus .inp: *NODE, *ELEMENT (C3D8 family), one element set per material
// named EB<material> (automesh's naming), read and written.

#include <hexflow/IO/internal/ecosystem.h>
#include <hexflow/IO/internal/formats.h>

#include <algorithm>
#include <map>

namespace hexflow {
namespace internal {
namespace {

std::string upper(std::string_view s) {
  std::string u(s);
  for (char& c : u) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return u;
}

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t p = 0;
  for (;;) {
    const std::size_t e = line.find(',', p);
    out.push_back(trim(line.substr(p, e == std::string_view::npos ? std::string_view::npos : e - p)));
    if (e == std::string_view::npos) break;
    p = e + 1;
  }
  if (!out.empty() && out.back().empty()) out.pop_back();  // trailing comma
  return out;
}

/// The value of PARAM=VALUE on a keyword line (upper-cased key), empty if absent.
std::string parameter(const std::vector<std::string_view>& fields, const char* key) {
  for (std::size_t i = 1; i < fields.size(); ++i) {
    const std::size_t eq = fields[i].find('=');
    if (eq != std::string_view::npos && upper(trim(fields[i].substr(0, eq))) == key)
      return std::string(trim(fields[i].substr(eq + 1)));
  }
  return std::string();
}

/// Material of an element set name: EB<m> / EBm<m> (negative), else none.
bool material_of_set(const std::string& name, int& m) {
  const std::string u = upper(name);
  std::int64_t v;
  if (u.size() > 3 && u.compare(0, 3, "EBM") == 0 && parse_int(std::string_view(u).substr(3), v) && v > 0 && v <= INT32_MAX + 1LL) {
    m = static_cast<int>(-v);
    return true;
  }
  if (u.size() > 2 && u.compare(0, 2, "EB") == 0 && parse_int(std::string_view(u).substr(2), v) && v >= INT32_MIN && v <= INT32_MAX) {
    m = static_cast<int>(v);
    return true;
  }
  return false;
}

std::string set_name(int m) { return m >= 0 ? "EB" + std::to_string(m) : "EBm" + std::to_string(-static_cast<std::int64_t>(m)); }

} // namespace

void read_abaqus(Tokenizer& tok, Hex_mesh_data& mesh, std::vector<std::string>& warnings) {
  enum Section { none, node, element, elset, skip } section = none;
  Tag_map nodes(static_cast<std::int64_t>(tok.remaining() / 40));
  std::vector<std::int64_t> node_tags;
  std::vector<std::array<std::int64_t, 8>> elements;  // node tags
  std::vector<std::int64_t> element_tags;
  std::vector<int> element_material;  // -1 unknown... stored with a flag
  std::vector<char> has_material;
  std::vector<std::string> element_set_of;  // per element block name, resolved later
  std::map<std::string, std::vector<std::int64_t>> elsets;  // *ELSET contents (element tags)
  std::vector<std::pair<std::string, std::size_t>> set_order;
  std::string current_elset;
  bool generate = false;
  std::int64_t skipped = 0;
  std::map<std::string, std::int64_t> skipped_types;
  std::vector<std::int64_t> pending;  // element record continued over lines
  long pending_line = 0;
  std::string current_block_set;
  while (!tok.at_end()) {
    const std::string_view line = tok.rest_of_line();
    const long ln = tok.line();
    if (line.size() >= 2 && line[0] == '*' && line[1] == '*') continue;  // comment
    if (!line.empty() && line[0] == '*') {
      if (!pending.empty()) tok.fail_at(pending_line, "incomplete element record (" + std::to_string(pending.size()) + " values)");
      const auto fields = split_commas(line);
      const std::string kw = upper(fields[0]);
      if (kw == "*NODE") {
        section = node;
      } else if (kw == "*ELEMENT") {
        const std::string type = upper(parameter(fields, "TYPE"));
        current_block_set = parameter(fields, "ELSET");
        if (type.compare(0, 4, "C3D8") == 0 || type == "SC8R") {
          section = element;
        } else if (type.compare(0, 3, "C3D") == 0) {
          tok.fail("unsupported volume element type " + type + " (only hexahedra: C3D8, C3D8R, C3D8I, C3D8H...)");
        } else {
          section = skip;
          skipped_types[type] += 0;
          current_elset = type;
        }
      } else if (kw == "*ELSET") {
        section = elset;
        current_elset = parameter(fields, "ELSET");
        generate = false;
        for (std::size_t i = 1; i < fields.size(); ++i) if (upper(fields[i]) == "GENERATE") generate = true;
        if (!elsets.count(current_elset)) set_order.emplace_back(current_elset, set_order.size());
        elsets[current_elset];
      } else {
        section = none;  // any other keyword: its data lines are skipped
      }
      continue;
    }
    if (trim(line).empty()) continue;
    const auto fields = split_commas(line);
    switch (section) {
      case node: {
        std::int64_t t;
        double x[3] = {0, 0, 0};
        if (fields.size() < 3 || !parse_int(fields[0], t)) tok.fail("expected a node record 'id, x, y[, z]', found " + quoted(line));
        for (std::size_t a = 1; a < fields.size() && a <= 3; ++a)
          if (!parse_real(fields[a], x[a - 1])) tok.fail("node " + std::to_string(t) + ": bad coordinate " + quoted(fields[a]));
        if (!nodes.insert(t, static_cast<Index>(mesh.points.size()))) tok.fail("node " + std::to_string(t) + " defined twice");
        mesh.points.push_back({{x[0], x[1], x[2]}});
        break;
      }
      case element: {
        if (pending.empty()) pending_line = ln;
        for (std::string_view f : fields) {
          std::int64_t v;
          if (!parse_int(f, v)) tok.fail("expected an element record 'id, n1, ..., n8', found " + quoted(f));
          pending.push_back(v);
        }
        if (pending.size() > 9) tok.fail_at(pending_line, "element " + std::to_string(pending[0]) + " has more than 8 nodes");
        if (pending.size() == 9) {
          std::array<std::int64_t, 8> e;
          std::copy(pending.begin() + 1, pending.end(), e.begin());
          elements.push_back(e);
          element_tags.push_back(pending[0]);
          element_set_of.push_back(current_block_set);
          pending.clear();
        }
        break;
      }
      case elset: {
        auto& s = elsets[current_elset];
        std::vector<std::int64_t> v;
        for (std::string_view f : fields) {
          std::int64_t x;
          if (!parse_int(f, x)) {
            if (!f.empty() && !std::isdigit(static_cast<unsigned char>(f[0])) && f[0] != '-') {
              // a nested set name
              auto it = elsets.find(std::string(f));
              if (it == elsets.end()) tok.fail("unknown element set " + quoted(f));
              s.insert(s.end(), it->second.begin(), it->second.end());
              continue;
            }
            tok.fail("bad element id " + quoted(f) + " in *ELSET " + current_elset);
          }
          v.push_back(x);
        }
        if (generate) {
          if (v.size() < 2) tok.fail("*ELSET GENERATE needs 'first, last[, step]'");
          const std::int64_t step = v.size() > 2 ? v[2] : 1;
          if (step <= 0 || v[1] < v[0] || (v[1] - v[0]) / step > 100000000) tok.fail("bad GENERATE range");
          for (std::int64_t x = v[0]; x <= v[1]; x += step) s.push_back(x);
        } else {
          s.insert(s.end(), v.begin(), v.end());
        }
        break;
      }
      case skip: ++skipped; ++skipped_types[current_elset]; break;
      case none: break;
    }
  }
  if (!pending.empty()) tok.fail_at(pending_line, "incomplete element record at the end of the file");
  // Materials: from the ELSET of the *ELEMENT line, overridden by *ELSET sets named EB<m>.
  const std::size_t ne = elements.size();
  mesh.hexes.resize(ne);
  mesh.materials.assign(ne, 0);
  std::vector<char> assigned(ne, 0);
  std::map<std::string, int> other_sets;  // names that are not EB<m>: numbered in order
  auto material_for = [&](const std::string& name, int& m) {
    if (name.empty()) return false;
    if (material_of_set(name, m)) return true;
    auto it = other_sets.find(name);
    if (it == other_sets.end()) it = other_sets.emplace(name, static_cast<int>(other_sets.size()) + 1).first;
    m = it->second;
    return true;
  };
  Tag_map element_index(static_cast<std::int64_t>(ne));
  for (std::size_t e = 0; e < ne; ++e) {
    if (!element_index.insert(element_tags[e], static_cast<Index>(e)))
      throw Input_error(tok.file(), 0, "element " + std::to_string(element_tags[e]) + " defined twice");
    for (int c = 0; c < 8; ++c) {
      const Index v = nodes.find(elements[e][static_cast<std::size_t>(c)]);
      if (v < 0)
        throw Input_error(tok.file(), 0, "element " + std::to_string(element_tags[e]) + ": undefined node " +
                                             std::to_string(elements[e][static_cast<std::size_t>(c)]));
      mesh.hexes[e][static_cast<std::size_t>(c)] = v;
    }
    int m;
    if (material_for(element_set_of[e], m)) { mesh.materials[e] = m; assigned[e] = 1; }
  }
  for (const auto& [name, order] : set_order) {
    int m;
    if (!material_of_set(name, m)) continue;  // only EB<m> sets define materials
    for (std::int64_t t : elsets[name]) {
      const Index e = element_index.find(t);
      if (e >= 0) { mesh.materials[static_cast<std::size_t>(e)] = m; assigned[static_cast<std::size_t>(e)] = 1; }
    }
  }
  if (!other_sets.empty()) {
    std::string list;
    for (const auto& [name, m] : other_sets) list += (list.empty() ? "" : ", ") + name + " -> " + std::to_string(m);
    warnings.push_back("element sets not named EB<id> numbered as materials: " + list);
  }
  const auto unassigned = std::count(assigned.begin(), assigned.end(), 0);
  if (unassigned > 0) warnings.push_back(std::to_string(unassigned) + " elements in no element set: material 0");
  std::vector<std::pair<std::string, std::int64_t>> sk;
  for (const auto& [type, n] : skipped_types) sk.emplace_back("of type " + type, n);
  const std::string w = skipped_cells_warning(sk);
  if (!w.empty()) warnings.push_back(w);
  order_hexes_by_tag(mesh, element_tags);
}

void write_abaqus(Output& out, const Hex_mesh_data& mesh) {
  out.text("** written by hexflow: one element set EB<material> per material\n");
  out.text("*NODE, NSET=ALLNODES\n");
  for (std::size_t i = 0; i < mesh.points.size(); ++i) {
    out.integer(static_cast<std::int64_t>(i + 1));
    for (double x : mesh.points[i]) {
      out.text(", ");
      out.real(x);
    }
    out.put('\n');
  }
  std::map<int, std::vector<std::size_t>> by_material;
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h) by_material[mesh.materials[h]].push_back(h);
  for (const auto& [m, hexes] : by_material) {
    out.text("*ELEMENT, TYPE=C3D8, ELSET=");
    out.text(set_name(m));
    out.put('\n');
    for (std::size_t h : hexes) {
      out.integer(static_cast<std::int64_t>(h + 1));
      for (Index v : mesh.hexes[h]) {
        out.text(", ");
        out.integer(v + 1);
      }
      out.put('\n');
    }
  }
}

} // namespace internal
} // namespace hexflow
