// SPDX-License-Identifier: AGPL-3.0-or-later
// ProgressBar into a stream that is not a terminal: plain lines, one per tenth at most,
// nothing before the first second, no carriage returns or escape codes.
#include "apps/progress.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

namespace tet {
namespace {

std::string contents(std::FILE* file) {
  std::fflush(file);
  std::rewind(file);
  std::string text;
  for (int c; (c = std::fgetc(file)) != EOF;) text += char(c);
  return text;
}

TEST(ProgressBar, IntoAFileOneLinePerTenth) {
  std::FILE* file = std::tmpfile();
  ASSERT_NE(file, nullptr);
  {
    ProgressBar bar("tracing", true, file);
    bar.update(1, 100);  // within the first second: nothing
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    for (size_t done = 1; done <= 1000; ++done) bar.update(done, 1000);
    bar.update(1000, 1000);
  }
  const std::string text = contents(file);
  std::fclose(file);
  EXPECT_EQ(text.find('\r'), std::string::npos) << text;
  EXPECT_EQ(text.find('\033'), std::string::npos) << text;
  EXPECT_EQ(text,
            "tracing 10%\ntracing 20%\ntracing 30%\ntracing 40%\ntracing 50%\n"
            "tracing 60%\ntracing 70%\ntracing 80%\ntracing 90%\ntracing 100%\n");
}

TEST(ProgressBar, QuickTasksAndDisabledBarsPrintNothing) {
  std::FILE* file = std::tmpfile();
  ASSERT_NE(file, nullptr);
  {
    ProgressBar quick("quick", true, file);
    for (size_t done = 1; done <= 10; ++done) quick.update(done, 10);
    ProgressBar off("off", false, file);
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    off.update(5, 10);
  }
  EXPECT_EQ(contents(file), "");
  std::fclose(file);
}

}  // namespace
}  // namespace tet
