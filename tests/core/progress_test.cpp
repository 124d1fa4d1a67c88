#include "graspmap/core/progress.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

using namespace graspmap;

namespace {

/// What the line wrote to a temporary file.
std::string written(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string out;
  for (int c; (c = std::fgetc(f)) != EOF;) out += static_cast<char>(c);
  return out;
}

}  // namespace

// The text says done/total, the percentage rounded down (99 % until the end), the rate and the
// time left rounded up.
TEST(ProgressLine, TextSaysDoneRateAndTimeLeft) {
  const ProgressLine p("voxels", "", true, nullptr);
  EXPECT_EQ(p.text(250, 1000, 10.0), "voxels 250/1000 (25%)  25.0 voxels/s  ETA 30 s");
  EXPECT_EQ(p.text(999, 1000, 9.99), "voxels 999/1000 (99%)  100.0 voxels/s  ETA 1 s");
  EXPECT_EQ(p.text(1000, 1000, 20.0), "voxels 1000/1000 (100%)  50.0 voxels/s  ETA 0 s");
  const ProgressLine q("poses", "mu 0.5: ", true, nullptr);
  EXPECT_EQ(q.text(3, 12, 2.0), "mu 0.5: poses 3/12 (25%)  1.50 poses/s  ETA 6 s");
  EXPECT_EQ(q.text(0, 0, 0.0), "mu 0.5: poses 0/0 (100%)  0.00 poses/s  ETA 0 s");
  EXPECT_EQ(q.text(0, 5, 0.0), "mu 0.5: poses 0/5 (0%)  0.00 poses/s  ETA 0 s");
}

// A disabled line (a script: --quiet, --json or no terminal) writes nothing; an enabled one
// draws in place, throttles, and ends with one newline when done, then stays silent.
TEST(ProgressLine, DrawsOnlyWhenEnabledAndEndsOnce) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    ProgressLine off("voxels", "", false, f);
    off(1, 2);
    off(2, 2);
    EXPECT_EQ(written(f), "");
  }
  ProgressLine on("voxels", "", true, f);
  on(1, 4);  // the first call draws
  on(2, 4);  // within 200 ms of it: throttled
  on(4, 4);  // done: always drawn, with the newline
  on(4, 4);  // after the end: nothing
  const std::string out = written(f);
  EXPECT_EQ(std::count(out.begin(), out.end(), '\r'), 2) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_NE(out.find("\rvoxels 1/4 (25%)"), std::string::npos) << out;
  EXPECT_NE(out.find("\rvoxels 4/4 (100%)"), std::string::npos) << out;
  EXPECT_EQ(out.back(), '\n');
  on.finish();  // already ended: no second newline
  EXPECT_EQ(written(f), out);
  // A line stopped short of its total is ended by finish(), once.
  ProgressLine cut("cells", "", true, f);
  cut(1, 10);
  cut.finish();
  cut.finish();
  const std::string more = written(f).substr(out.size());
  EXPECT_EQ(more.rfind("\rcells 1/10 (10%)", 0), 0u) << more;
  EXPECT_EQ(std::count(more.begin(), more.end(), '\n'), 1) << more;
  std::fclose(f);
}
