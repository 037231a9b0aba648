#include "tools/replay/replay_page.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sb::replay {
namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": missing (rebuild; three.js comes from `npm ci`)");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Inside <script> the HTML parser ends the element at "</script" and changes state at "<!--",
// whatever the script's type: the page's own inserts must contain neither.
std::string script_safe(std::string text, const std::string& what) {
  if (text.find("</script") != std::string::npos || text.find("<!--") != std::string::npos) {
    throw std::runtime_error(what + " contains </script or <!--: cannot be inlined");
  }
  return text;
}

void replace_once(std::string& page, const std::string& marker, const std::string& text) {
  const std::size_t at = page.find(marker);
  if (at == std::string::npos) throw std::runtime_error("replay page template lacks " + marker);
  page.replace(at, marker.size(), text);
}

}  // namespace

std::string render_page(const nlohmann::json& data) {
  const std::string page_dir = SB_REPLAY_PAGE_DIR;
  const std::string three_dir = SB_REPLAY_THREE_DIR;
  std::string page = read_file(page_dir + "/replay.html");
  // JSON may hold "</" in a string (a run directory's name): "<\/" is the same JSON string.
  std::string json = data.dump();
  for (std::size_t at = json.find("</"); at != std::string::npos; at = json.find("</", at + 3)) {
    json.replace(at, 2, "<\\/");
  }
  for (std::size_t at = json.find("<!--"); at != std::string::npos; at = json.find("<!--", at)) {
    json.replace(at, 1, "\\u003c");
  }
  // Each insert is placed once; the texts are inserted last-marker-first so no insert is searched.
  replace_once(page, "@REPLAY_APP@", script_safe(read_file(page_dir + "/replay.js"), "replay.js"));
  replace_once(page, "@THREE_CONTROLS@",
               script_safe(read_file(three_dir + "/OrbitControls.js"), "OrbitControls.js"));
  replace_once(page, "@THREE_MODULE@",
               script_safe(read_file(three_dir + "/three.module.js"), "three.module.js"));
  replace_once(page, "@THREE_CORE@",
               script_safe(read_file(three_dir + "/three.core.js"), "three.core.js"));
  replace_once(page, "@REPLAY_DATA@", json);
  replace_once(page, "@REPLAY_CSS@", read_file(page_dir + "/replay.css"));
  return page;
}

}  // namespace sb::replay
