#include "kiln/core/progress.h"
#include "kiln/core/log.h"

#include <sstream>

#include <gtest/gtest.h>

namespace kiln {
namespace {

using Clock = ProgressReporter::Clock;

TEST(Progress, PlainStylePrintsALinePerTenPercentWithAnEta) {
  std::ostringstream out;
  ProgressReporter p(out, ProgressReporter::Style::plain);
  Clock::time_point t0{};
  for (int i = 0; i <= 100; ++i) p.update("bake", i / 100.0, t0 + std::chrono::seconds(i));
  std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 11) << text;
  EXPECT_NE(text.find("kiln: bake: 0%\n"), std::string::npos) << text;
  // Halfway after 50 s at a steady rate: 50 s left.
  EXPECT_NE(text.find("kiln: bake: 50% (ETA 00:50)\n"), std::string::npos) << text;
  EXPECT_NE(text.find("kiln: bake: 100%\n"), std::string::npos) << text;
}

TEST(Progress, BarStyleRedrawsOneLineWithEta) {
  std::ostringstream out;
  ProgressReporter p(out, ProgressReporter::Style::bar);
  Clock::time_point t0{};
  p.update("atlas", 0.0, t0 + std::chrono::seconds(1));
  p.update("atlas", 0.25, t0 + std::chrono::seconds(11));
  p.finish();
  std::string text = out.str();
  EXPECT_NE(text.find("\ratlas [#######.......................]  25.0% ETA 00:30"), std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');
}

TEST(Progress, QuietPrintsNothing) {
  std::ostringstream out;
  {
    ProgressReporter p(out, ProgressReporter::Style::quiet);
    p.update("bake", 0.5);
    p.update("bake", 1.0);
  }
  EXPECT_TRUE(out.str().empty());
}

TEST(Progress, CancelIsSeenByTheCallback) {
  std::ostringstream out;
  ProgressReporter p(out, ProgressReporter::Style::quiet);
  ProgressFn fn = p.callback();
  EXPECT_TRUE(fn("bake", 0.1));
  p.cancel();
  EXPECT_FALSE(fn("bake", 0.2));
  EXPECT_TRUE(report(ProgressFn{}, "x", 0.5));  // no callback: go on
}

TEST(Progress, EtaFormatting) {
  EXPECT_EQ(ProgressReporter::format_eta(-1.0), "--:--");
  EXPECT_EQ(ProgressReporter::format_eta(59.4), "00:59");
  EXPECT_EQ(ProgressReporter::format_eta(3725.0), "1:02:05");
}

TEST(Log, SinkReceivesLevelsAndMessages) {
  std::vector<std::pair<log::Level, std::string>> got;
  log::set_sink([&](log::Level level, std::string_view m) { got.emplace_back(level, std::string(m)); });
  log::warn("scene.glb: 3 degenerate triangles");
  log::info("loaded");
  log::set_sink({});
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].first, log::Level::warning);
  EXPECT_EQ(got[0].second, "scene.glb: 3 degenerate triangles");
  EXPECT_EQ(got[1].first, log::Level::info);
}

}  // namespace
}  // namespace kiln
