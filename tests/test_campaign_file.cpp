// Campaign files: what a good file expands to, and a line-numbered error
// for each kind of mistake (nothing is sent for a bad file: it is read
// whole before the campaign starts).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "chute_client/campaign_file.hpp"
#include "chute_client/errors.hpp"

using namespace chute::client;

namespace {

const char* kGood = R"(# a campaign
[campaign]
name = "c1"
servers = ["127.0.0.1:5555"]

[defaults]
scene = { preset = "standard", pile_count = 500, contact = { mu = 0.4 } }
run_time = 30

[[point]]
name = "source"
scene = { tilt_deg = 24 }
protocol = """
run 2 tau
checkpoint
stop
"""

[[grid]]
name = "n{pile_count}-t{tilt_deg}"
vary = { tilt_deg = [20, 22.5], pile_count = [500, 1000] }
protocol = "wait steady\ntilt 18 rate=1\nrun 1 tau"

[[point]]
name = "branch"
from = "source"
from_step = 10000
scene = { tilt_deg = 18 }
protocol = "run 1 tau\nstop"
)";

TEST(CampaignFile, AGoodFileExpandsItsGridInOrder) {
  const Campaign c = parse_campaign(kGood, "good.toml");
  EXPECT_EQ(c.name, "c1");
  EXPECT_EQ(c.output, "c1");
  EXPECT_EQ(c.servers, std::vector<std::string>{"127.0.0.1:5555"});
  std::vector<std::string> names;
  for (const auto& p : c.points) names.push_back(p.name);
  // The first varied field in name order (pile_count) changes slowest.
  EXPECT_EQ(names, (std::vector<std::string>{"source", "n500-t20", "n500-t22.5", "n1000-t20", "n1000-t22.5",
                                             "branch"}));
  const CampaignPoint& grid = c.points[2];
  EXPECT_EQ(grid.scene.preset(), "standard");
  EXPECT_EQ(grid.scene.pile_count(), 500);
  EXPECT_DOUBLE_EQ(grid.scene.tilt_deg(), 22.5);
  EXPECT_DOUBLE_EQ(grid.scene.contact().mu(), 0.4);  // from the defaults
  EXPECT_EQ(grid.run_time, 30.0);
  ASSERT_EQ(grid.protocol.size(), 3u);
  EXPECT_EQ(grid.protocol[0].kind, ProtocolStep::Kind::WaitState);
  const CampaignPoint& branch = c.points.back();
  EXPECT_EQ(branch.from, "source");
  EXPECT_EQ(branch.from_step, 10000);
  EXPECT_TRUE(branch.scene.preset().empty()) << "a fork's scene holds only what changes";
  EXPECT_DOUBLE_EQ(branch.scene.tilt_deg(), 18.0);
  EXPECT_FALSE(branch.scene.has_pile_count());
}

TEST(CampaignFile, AStateFileIsNamedRelativeToTheCampaignFile) {
  const Campaign c = parse_campaign(
      "[campaign]\nname = \"c\"\n[defaults]\nscene = { preset = \"standard\", pile_count = 700 }\n"
      "[[grid]]\nname = \"stop-{tilt_deg}\"\nfrom_state = \"../states/flow.h5\"\n"
      "vary = { tilt_deg = [18, 20] }\nprotocol = \"run 1 tau\\nstop\"\n",
      "/data/campaigns/c.toml");
  ASSERT_EQ(c.points.size(), 2u);
  for (const CampaignPoint& p : c.points) {
    EXPECT_EQ(p.from_state, "/data/states/flow.h5");
    EXPECT_TRUE(p.from.empty());
    EXPECT_TRUE(p.scene.preset().empty()) << "a fork's scene holds only what changes";
    EXPECT_FALSE(p.scene.has_pile_count());
  }
  EXPECT_DOUBLE_EQ(c.points[1].scene.tilt_deg(), 20.0);
  EXPECT_EQ(plan_of(c).points(0).from_state(), "/data/states/flow.h5");
}

// The error for `text`, which must be refused.
std::string error_of(const std::string& text) {
  try {
    parse_campaign(text, "bad.toml");
  } catch (const ClientError& e) {
    EXPECT_EQ(e.code(), kUsage);
    return e.what();
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return "";
}

const std::string kHead = "[campaign]\nname = \"c\"\n";  // lines 1-2

TEST(CampaignFile, EachMistakeNamesItsLine) {
  EXPECT_EQ(
      error_of(kHead + "[[point]]\nname = \"a\"\nprotocol = \"stop\"\ncolour = 3\n"),
      "bad.toml:6: point: unknown key 'colour' (from, from_state, from_step, name, protocol, protocol_file, "
      "run_time, scene)");
  EXPECT_NE(error_of(kHead + "[[point]\n").find("bad.toml:3:"), std::string::npos);  // TOML syntax
  EXPECT_NE(error_of(kHead + "[[point]]\nname = \"a\"\nprotocol = \"run 1 tau\\ntilt abc\\nstop\"\n")
                .find("bad.toml:5: point a: protocol line 2: tilt: 'abc' is not a number"),
            std::string::npos);
  EXPECT_NE(error_of(kHead + "[[point]]\nname = \"a\"\nprotocol = \"start\\nstop\"\n")
                .find("protocol line 1: start"),
            std::string::npos);
  EXPECT_NE(error_of(kHead + "[[point]]\nname = \"a\"\nprotocol = \"record x.h5\\nstop\"\n").find("record"),
            std::string::npos);
  EXPECT_NE(error_of(kHead + "[[point]]\nname = \"a\"\nprotocol = \"run 1 tau\"\n")
                .find("bad.toml:3: point a never ends"),
            std::string::npos);
  EXPECT_NE(error_of(kHead + "[[point]]\nname = \"a\"\nscene = { tilt_dge = 3 }\nprotocol = \"stop\"\n")
                .find("tilt_dge"),
            std::string::npos);
  EXPECT_NE(
      error_of(kHead +
               "[[point]]\nname = \"a\"\nprotocol = \"stop\"\n[[point]]\nname = \"a\"\nprotocol = \"stop\"\n")
          .find("bad.toml:6: point a is defined twice (first on line 3)"),
      std::string::npos);
  EXPECT_NE(
      error_of(kHead + "[[point]]\nname = \"b\"\nfrom = \"a\"\nprotocol = \"stop\"\n").find("bad.toml:3:"),
      std::string::npos);
  EXPECT_NE(error_of(kHead + "[[grid]]\nname = \"g{n}\"\nvary = { tilt_deg = [1, 2] }\nprotocol = \"stop\"\n")
                .find("bad.toml:4: grid.name"),
            std::string::npos);
  EXPECT_NE(error_of(kHead + "[[point]]\nname = \"a/b\"\nprotocol = \"stop\"\n").find("names files"),
            std::string::npos);
  EXPECT_NE(error_of("[defaults]\nrun_time = 3\n").find("no [campaign]"), std::string::npos);
  EXPECT_NE(
      error_of(kHead + "[[point]]\nname = \"a\"\nfrom = \"b\"\nfrom_state = \"s.h5\"\nprotocol = \"stop\"\n")
          .find("bad.toml:6: point a: give from (a point) or from_state (a file), not both"),
      std::string::npos);
  EXPECT_NE(
      error_of(kHead + "[[point]]\nname = \"a\"\nfrom_state = \"s.h5\"\nfrom_step = 3\nprotocol = \"stop\"\n")
          .find("bad.toml:5: point a.from_step: a state file holds one step"),
      std::string::npos);
  EXPECT_NE(error_of(kHead + "[[point]]\nname = \"a\"\nfrom_state = \"\"\nprotocol = \"stop\"\n")
                .find("bad.toml:5: point a.from_state: empty path"),
            std::string::npos);
  EXPECT_NE(
      error_of(kHead + "[[point]]\nname = \"a\"\nfrom_state = \"s.h5\"\nscene = { preset = \"standard\" }\n"
                       "protocol = \"stop\"\n")
          .find("bad.toml:3: point a: a state file's run brings its scene: no preset"),
      std::string::npos);
  EXPECT_NE(error_of(kHead).find("no points"), std::string::npos);
}

}  // namespace
