#include "chute_client/campaign_file.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "chute_client/errors.hpp"
#include "chute_scenejson/scene_error.hpp"
#include "chute_scenejson/scene_json.hpp"

namespace chute::client {

namespace {

class CampaignError : public std::runtime_error {
 public:
  CampaignError(int at, const std::string& message) : std::runtime_error(message), line(at) {}
  int line;
};

int line_of(const toml::node& node) { return static_cast<int>(node.source().begin.line); }

void only_keys(const toml::table& table, const std::set<std::string>& allowed, const std::string& where) {
  for (auto&& [key, value] : table) {
    if (allowed.count(std::string(key.str()))) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    throw CampaignError(line_of(value),
                        where + ": unknown key '" + std::string(key.str()) + "' (" + list + ")");
  }
}

std::string text_of(const toml::node& node, const std::string& what) {
  if (auto s = node.value<std::string>()) return *s;
  throw CampaignError(line_of(node), what + ": expected a string");
}

double number_of(const toml::node& node, const std::string& what) {
  if (auto d = node.value<double>()) return *d;
  throw CampaignError(line_of(node), what + ": expected a number");
}

// A value as it goes into a point's name: 24, 22.5, MONOLAYER.
std::string name_text(const toml::node& node) {
  if (auto i = node.as_integer()) return std::to_string(i->get());
  if (auto d = node.as_floating_point()) {
    std::ostringstream s;
    s << d->get();
    return s.str();
  }
  if (auto s = node.as_string()) return s->get();
  throw CampaignError(line_of(node), "vary: values must be numbers or strings");
}

const toml::table& table_of(const toml::node& node, const std::string& what) {
  if (auto t = node.as_table()) return *t;
  throw CampaignError(line_of(node), what + ": expected a table");
}

v1::Scene scene_of(const toml::table& table, const std::string& what) {
  std::ostringstream json;
  json << toml::json_formatter{table};
  try {
    return scenefile::scene_from_json(json.str(), what);
  } catch (const scenefile::SceneError& e) {
    throw CampaignError(line_of(table), e.what());
  }
}

// What [defaults], [[point]] and [[grid]] share.
struct Recipe {
  v1::Scene scene;
  std::optional<double> run_time;
  std::string from;
  std::optional<long long> from_step;
  std::string from_state;
  std::string protocol_text;
  int protocol_line = 0;        // where the protocol text starts (a file: 0)
  std::string protocol_source;  // "" inline, else the file's path
};

void read_recipe(const toml::table& table, const std::string& where, const std::filesystem::path& folder,
                 Recipe& recipe) {
  if (auto n = table.get("scene"))
    recipe.scene.MergeFrom(scene_of(table_of(*n, where + ".scene"), where + ".scene"));
  if (auto n = table.get("run_time")) {
    recipe.run_time = number_of(*n, where + ".run_time");
    if (!(*recipe.run_time > 0))
      throw CampaignError(line_of(*n), where + ".run_time: must be a positive number of tau");
  }
  if (auto n = table.get("from")) recipe.from = text_of(*n, where + ".from");
  if (auto n = table.get("from_state")) {
    const std::string file = text_of(*n, where + ".from_state");
    if (file.empty()) throw CampaignError(line_of(*n), where + ".from_state: empty path");
    if (table.get("from"))
      throw CampaignError(line_of(*n), where + ": give from (a point) or from_state (a file), not both");
    if (table.get("from_step"))
      throw CampaignError(line_of(*n),
                          where + ".from_step: a state file holds one step; from_step is for from");
    recipe.from_state = std::filesystem::absolute(folder / file).lexically_normal().string();
  }
  if (auto n = table.get("from_step")) {
    const auto step = n->value<long long>();
    if (!step || *step < 0) throw CampaignError(line_of(*n), where + ".from_step: expected a step >= 0");
    recipe.from_step = *step;
  }
  const auto* inline_text = table.get("protocol");
  const auto* file = table.get("protocol_file");
  if (inline_text && file)
    throw CampaignError(line_of(*file), where + ": give protocol or protocol_file, not both");
  if (inline_text) {
    recipe.protocol_text = text_of(*inline_text, where + ".protocol");
    recipe.protocol_line = line_of(*inline_text);
    recipe.protocol_source.clear();
  }
  if (file) {
    const std::filesystem::path path = folder / text_of(*file, where + ".protocol_file");
    std::ifstream in(path);
    if (!in) throw CampaignError(line_of(*file), where + ".protocol_file: cannot read " + path.string());
    std::stringstream text;
    text << in.rdbuf();
    recipe.protocol_text = text.str();
    recipe.protocol_line = line_of(*file);
    recipe.protocol_source = path.string();
  }
}

// A point or grid that starts from another run's state (a point of the
// file, or a state file): its scene holds only what changes, not the defaults.
bool forks(const toml::table& table) { return table.get("from") || table.get("from_state"); }

bool good_name(const std::string& name) {
  if (name.empty() || name.size() > 100 || name[0] == '.') return false;
  for (const char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) return false;
  return true;
}

CampaignPoint make_point(const std::string& name, int line, const Recipe& recipe) {
  if (!good_name(name))
    throw CampaignError(line,
                        "point name '" + name + "': use letters, digits, '-', '_' and '.' (it names files)");
  CampaignPoint p;
  p.name = name;
  p.line = line;
  p.scene = recipe.scene;
  p.run_time = recipe.run_time;
  p.from = recipe.from;
  p.from_step = recipe.from_step;
  p.from_state = recipe.from_state;
  p.protocol_text = recipe.protocol_text;
  if (recipe.protocol_text.empty())
    throw CampaignError(line, "point " + name + ": no protocol (protocol or protocol_file)");
  ProtocolRules rules;
  rules.needs_start = false;
  rules.allow_record = false;
  rules.why_no_start = "the campaign starts each point from its scene";
  rules.why_no_record = "the campaign records each point to <output>/<point>.h5";
  try {
    p.protocol = parse_protocol(recipe.protocol_text, rules);
  } catch (const ProtocolError& e) {
    const std::string source = recipe.protocol_source.empty() ? "protocol" : recipe.protocol_source;
    throw CampaignError(recipe.protocol_line, "point " + name + ": " + source + " " + e.what());
  }
  const ProtocolStep& last = p.protocol.back();
  const bool ends = last.kind == ProtocolStep::Kind::Stop ||
                    (last.kind == ProtocolStep::Kind::WaitState && last.state == "finished");
  if (!ends && !p.run_time)
    throw CampaignError(line,
                        "point " + name + " never ends: give it a run_time, or end its protocol with stop");
  return p;
}

// The grid's points: every combination of the varied values, the first
// varied field (in name order) changing slowest.
void expand_grid(const toml::table& grid, const Recipe& base, const std::filesystem::path& folder,
                 std::vector<CampaignPoint>& points) {
  only_keys(
      grid,
      {"name", "scene", "run_time", "from", "from_step", "from_state", "protocol", "protocol_file", "vary"},
      "grid");
  const int line = line_of(grid);
  Recipe recipe = base;
  if (forks(grid)) recipe.scene.Clear();
  read_recipe(grid, "grid", folder, recipe);
  const auto* name_node = grid.get("name");
  if (!name_node) throw CampaignError(line, "grid: needs a name template, for example \"t{tilt_deg}\"");
  const std::string name_template = text_of(*name_node, "grid.name");
  const auto* vary_node = grid.get("vary");
  if (!vary_node) throw CampaignError(line, "grid: needs vary = {field = [values], ...}");
  const toml::table& vary = table_of(*vary_node, "grid.vary");
  std::vector<std::pair<std::string, const toml::array*>> axes;
  for (auto&& [key, value] : vary) {
    const auto* values = value.as_array();
    if (!values || values->empty())
      throw CampaignError(line_of(value),
                          "grid.vary." + std::string(key.str()) + ": expected a non-empty array");
    axes.emplace_back(std::string(key.str()), values);
  }
  std::vector<std::size_t> index(axes.size(), 0);
  for (;;) {
    std::string name = name_template;
    toml::table fields;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      const toml::node& value = *axes[a].second->get(index[a]);
      const std::string placeholder = "{" + axes[a].first + "}";
      for (auto at = name.find(placeholder); at != std::string::npos; at = name.find(placeholder))
        name.replace(at, placeholder.size(), name_text(value));
      // A dotted field ("contact.mu") is a nested table.
      toml::table* target = &fields;
      std::string field = axes[a].first;
      for (auto dot = field.find('.'); dot != std::string::npos; dot = field.find('.')) {
        const std::string part = field.substr(0, dot);
        if (!target->contains(part)) target->insert(part, toml::table{});
        target = target->get(part)->as_table();
        field = field.substr(dot + 1);
      }
      target->insert_or_assign(field, value);
    }
    if (name.find('{') != std::string::npos)
      throw CampaignError(line_of(*name_node), "grid.name: '" + name + "' names a field that is not varied");
    Recipe point = recipe;
    point.scene.MergeFrom(scene_of(fields, "grid " + name));
    points.push_back(make_point(name, line, point));
    std::size_t a = axes.size();
    while (a-- > 0) {
      if (++index[a] < axes[a].second->size()) break;
      index[a] = 0;
    }
    if (a == static_cast<std::size_t>(-1)) break;
  }
}

Campaign parse(const std::string& text, const std::string& path) {
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw CampaignError(static_cast<int>(e.source().begin.line), std::string(e.description()));
  }
  only_keys(root, {"campaign", "defaults", "point", "grid"}, "campaign file");
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  Campaign c;
  c.path = path;
  const auto* head = root.get("campaign");
  if (!head) throw CampaignError(1, "no [campaign] table (name = \"...\")");
  const toml::table& campaign = table_of(*head, "campaign");
  only_keys(campaign, {"name", "output", "servers"}, "campaign");
  const auto* name = campaign.get("name");
  if (!name) throw CampaignError(line_of(campaign), "campaign: needs a name");
  c.name = text_of(*name, "campaign.name");
  if (!good_name(c.name))
    throw CampaignError(line_of(*name), "campaign.name: use letters, digits, '-', '_' and '.'");
  c.output = c.name;
  if (auto n = campaign.get("output")) c.output = text_of(*n, "campaign.output");
  if (auto n = campaign.get("servers")) {
    const auto* list = n->as_array();
    if (!list) throw CampaignError(line_of(*n), "campaign.servers: expected an array of \"host:port\"");
    for (const auto& s : *list) c.servers.push_back(text_of(s, "campaign.servers"));
  }
  Recipe defaults;
  if (auto n = root.get("defaults")) {
    const toml::table& t = table_of(*n, "defaults");
    only_keys(t, {"scene", "run_time", "protocol", "protocol_file"}, "defaults");
    read_recipe(t, "defaults", folder, defaults);
  }
  // Points and grids in file order.
  std::vector<std::pair<int, std::function<void()>>> blocks;
  const auto each = [&](const char* key, const std::function<void(const toml::table&)>& f) {
    if (auto n = root.get(key)) {
      const auto* list = n->as_array();
      if (!list) throw CampaignError(line_of(*n), std::string(key) + ": use [[" + key + "]] tables");
      for (const auto& item : *list) {
        const toml::table& t = table_of(item, key);
        blocks.emplace_back(line_of(t), [f, &t] { f(t); });
      }
    }
  };
  each("point", [&](const toml::table& t) {
    only_keys(t,
              {"name", "scene", "run_time", "from", "from_step", "from_state", "protocol", "protocol_file"},
              "point");
    const auto* n = t.get("name");
    if (!n) throw CampaignError(line_of(t), "point: needs a name");
    Recipe recipe = defaults;
    if (forks(t)) recipe.scene.Clear();
    read_recipe(t, "point " + text_of(*n, "point.name"), folder, recipe);
    c.points.push_back(make_point(text_of(*n, "point.name"), line_of(t), recipe));
  });
  each("grid", [&](const toml::table& t) { expand_grid(t, defaults, folder, c.points); });
  std::stable_sort(blocks.begin(), blocks.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [line, expand] : blocks) expand();
  if (c.points.empty()) throw CampaignError(line_of(root), "no points ([[point]] or [[grid]])");
  std::map<std::string, int> seen;
  for (const CampaignPoint& p : c.points) {
    if (!seen.emplace(p.name, p.line).second)
      throw CampaignError(p.line, "point " + p.name + " is defined twice (first on line " +
                                      std::to_string(seen[p.name]) + ")");
  }
  for (const CampaignPoint& p : c.points) {
    if (!p.from_state.empty() && !p.scene.preset().empty())
      throw CampaignError(p.line, "point " + p.name + ": a state file's run brings its scene: no preset");
    if (p.from.empty()) continue;
    if (!seen.count(p.from))
      throw CampaignError(p.line, "point " + p.name + ": from = \"" + p.from + "\": no such point");
    for (std::string at = p.from; !at.empty();) {
      if (at == p.name) throw CampaignError(p.line, "point " + p.name + ": its from chain comes back to it");
      const auto it = std::find_if(c.points.begin(), c.points.end(),
                                   [&](const CampaignPoint& q) { return q.name == at; });
      at = it->from;
    }
    if (!p.scene.preset().empty())
      throw CampaignError(p.line, "point " + p.name + ": a fork takes its source's scene: no preset");
  }
  return c;
}

}  // namespace

Campaign parse_campaign(const std::string& text, const std::string& path) {
  try {
    return parse(text, path);
  } catch (const CampaignError& e) {
    throw ClientError(kUsage, path + ":" + std::to_string(e.line) + ": " + e.what());
  }
}

Campaign load_campaign(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ClientError(kUsage, "cannot read campaign file " + path);
  std::stringstream text;
  text << in.rdbuf();
  return parse_campaign(text.str(), path);
}

v1::CampaignPlan plan_of(const Campaign& campaign) {
  v1::CampaignPlan plan;
  plan.set_campaign(campaign.name);
  plan.set_output(campaign.output);
  for (const CampaignPoint& p : campaign.points) {
    v1::CampaignPlannedPoint* out = plan.add_points();
    out->set_name(p.name);
    *out->mutable_scene() = p.scene;
    if (p.run_time) out->set_run_time(*p.run_time);
    out->set_from(p.from);
    if (p.from_step) out->set_from_step(*p.from_step);
    out->set_from_state(p.from_state);
    out->set_protocol(p.protocol_text);
  }
  return plan;
}

}  // namespace chute::client
