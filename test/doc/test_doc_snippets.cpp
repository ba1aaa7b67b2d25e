// The tutorials in doc/ quote the example programs: every block introduced by
//   <!-- snippet: examples/FILE.cpp NAME -->
// must be, line for line (common indentation removed), the code between
// "// [snippet:NAME]" and "// [/snippet]" in that file. The examples are
// compiled and run by ctest, so the code in the manual is code that runs.
// Every relative link of README.md and doc/**/*.md must name a file that exists.

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> dedent(std::vector<std::string> v) {
  std::size_t common = std::string::npos;
  for (const auto& l : v)
    if (l.find_first_not_of(' ') != std::string::npos) common = std::min(common, l.find_first_not_of(' '));
  if (common == std::string::npos) return v;
  for (auto& l : v) l = l.size() >= common ? l.substr(common) : std::string();
  return v;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

std::vector<std::string> snippet(const fs::path& file, const std::string& name) {
  std::vector<std::string> out;
  bool in = false;
  for (const auto& l : lines_of(file)) {
    if (trim(l) == "// [snippet:" + name + "]") { in = true; continue; }
    if (in && trim(l) == "// [/snippet]") return dedent(out);
    if (in) out.push_back(l);
  }
  return {};
}

} // namespace

TEST_CASE("doc: every quoted snippet is the code of its example", "[doc]") {
  const fs::path root = HEXFLOW_SOURCE_DIR;
  int quoted = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root / "doc")) {
    if (entry.path().extension() != ".md") continue;
    const auto doc = lines_of(entry.path());
    for (std::size_t i = 0; i < doc.size(); ++i) {
      const std::string l = trim(doc[i]);
      const std::string tag = "<!-- snippet: ";
      if (l.rfind(tag, 0) != 0) continue;
      std::istringstream spec(l.substr(tag.size()));
      std::string file, name;
      spec >> file >> name;
      CAPTURE(entry.path().string(), i + 1, file, name);
      const auto expected = snippet(root / file, name);
      REQUIRE(!expected.empty());
      REQUIRE(i + 1 < doc.size());
      REQUIRE(trim(doc[i + 1]).rfind("```", 0) == 0);
      std::vector<std::string> block;
      std::size_t j = i + 2;
      for (; j < doc.size() && trim(doc[j]) != "```"; ++j) block.push_back(doc[j]);
      std::ostringstream want;
      for (const auto& w : expected) want << w << "\n";
      CAPTURE(want.str());
      CHECK(dedent(block) == expected);
      ++quoted;
    }
  }
  CHECK(quoted >= 3);
}

namespace {

/// The relative targets of the markdown links `[text](target)` and images
/// `![alt](target)` of `file`, with their line: outside fenced code blocks and
/// inline code spans; http(s), mailto and same-page anchors are left out, a
/// `#fragment` or a `"title"` is cut off.
std::vector<std::pair<std::size_t, std::string>> relative_links(const fs::path& file) {
  std::vector<std::pair<std::size_t, std::string>> out;
  bool fenced = false;
  const auto doc = lines_of(file);
  for (std::size_t i = 0; i < doc.size(); ++i) {
    if (trim(doc[i]).rfind("```", 0) == 0) { fenced = !fenced; continue; }
    if (fenced) continue;
    std::string l; // the line without its code spans
    bool code = false;
    for (char c : doc[i]) {
      if (c == '`') { code = !code; continue; }
      if (!code) l += c;
    }
    for (std::size_t p = l.find("]("); p != std::string::npos; p = l.find("](", p + 2)) {
      const std::size_t e = l.find(')', p + 2);
      if (e == std::string::npos) break;
      std::string target = trim(l.substr(p + 2, e - p - 2));
      if (const auto blank = target.find_first_of(" \t"); blank != std::string::npos) target.resize(blank); // "title"
      if (target.empty() || target[0] == '#' || target.rfind("http://", 0) == 0 ||
          target.rfind("https://", 0) == 0 || target.rfind("mailto:", 0) == 0)
        continue;
      if (const auto hash = target.find('#'); hash != std::string::npos) target.resize(hash);
      out.emplace_back(i + 1, target);
    }
  }
  return out;
}

} // namespace

TEST_CASE("doc: every relative link resolves", "[doc]") {
  const fs::path root = HEXFLOW_SOURCE_DIR;
  std::vector<fs::path> pages = {root / "README.md"};
  for (const auto& entry : fs::recursive_directory_iterator(root / "doc"))
    if (entry.path().extension() == ".md") pages.push_back(entry.path());
  int checked = 0;
  for (const fs::path& page : pages) {
    for (const auto& [line, target] : relative_links(page)) {
      const fs::path resolved = (page.parent_path() / target).lexically_normal();
      CAPTURE(page.string(), line, target, resolved.string());
      CHECK(fs::exists(resolved));
      ++checked;
    }
  }
  CHECK(checked >= 10);
}
