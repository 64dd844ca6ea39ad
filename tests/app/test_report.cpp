// app/report.h: the headless progress line's figures. A budget's passes are
// not known ahead (a switch of method adds some), and the line counted
// tiles against an estimate: it could pass 100 % with a negative time left.
#include <gtest/gtest.h>

#include "report.h"

using namespace rt;

namespace {

TEST(Progress, ARenderOfKnownPassesCountsItsTiles) {
    const app::ProgressFigures half = app::progress_figures(50, 100, 2.0, 0.0, false);
    EXPECT_DOUBLE_EQ(half.share, 0.5);
    EXPECT_DOUBLE_EQ(half.left, 2.0);
    const app::ProgressFigures all = app::progress_figures(100, 100, 4.0, 0.0, false);
    EXPECT_DOUBLE_EQ(all.share, 1.0);
    EXPECT_DOUBLE_EQ(all.left, 0.0);
}

// A time budget: by the clock against the seconds its render has, whatever
// the tiles say (here twice the estimate, as after a switch).
TEST(Progress, ATimeBudgetCountsByItsClock) {
    const app::ProgressFigures f = app::progress_figures(200, 100, 1.5, 6.0, true);
    EXPECT_DOUBLE_EQ(f.share, 0.25);
    EXPECT_DOUBLE_EQ(f.left, 4.5);
    const app::ProgressFigures late = app::progress_figures(300, 100, 6.2, 6.0, true);  // its last pass runs over
    EXPECT_LT(late.share, 1.0);
    EXPECT_GE(late.share, 0.9);
    EXPECT_DOUBLE_EQ(late.left, 0.0);
}

// An error target past its upper bound of tiles (a switch): below 100 % and
// no time left below 0, until the render ends.
TEST(Progress, AnErrorTargetPastItsEstimateStaysBelowAll) {
    const app::ProgressFigures f = app::progress_figures(130, 100, 3.0, 0.0, true);
    EXPECT_LT(f.share, 1.0);
    EXPECT_GE(f.share, 0.9);
    EXPECT_GE(f.left, 0.0);
    const app::ProgressFigures early = app::progress_figures(10, 100, 1.0, 0.0, true);
    EXPECT_DOUBLE_EQ(early.share, 0.1);
    EXPECT_DOUBLE_EQ(early.left, 9.0);
}

}  // namespace
