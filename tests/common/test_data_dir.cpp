// common/data_dir.hpp's DataPathText: paths inside the data directory are
// written as the repository names them, any other path as given.
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "common/data_dir.hpp"

namespace fs = std::filesystem;

TEST(DataPathText, InsideTheDataDirectoryIsRepositoryRelative) {
  ::unsetenv("GRANRHEO_DATA");
  const fs::path data = fs::path(GRANRHEO_SOURCE_DIR) / "data";  // a test binary has no share/ beside it
  EXPECT_EQ(granrheo::DataDirectory(), data);
  EXPECT_EQ(granrheo::DataPathText((data / "paper" / "constants.csv").string()), "data/paper/constants.csv");
  EXPECT_EQ(granrheo::DataPathText((data / "plans" / ".." / "paper" / "x.csv").string()), "data/paper/x.csv");
  // Outside: unchanged, also a sibling whose name starts like the directory's.
  EXPECT_EQ(granrheo::DataPathText("/tmp/constants.csv"), "/tmp/constants.csv");
  EXPECT_EQ(granrheo::DataPathText(data.string() + "2/x.csv"), data.string() + "2/x.csv");
  EXPECT_EQ(granrheo::DataPathText("mine.csv"), "mine.csv");
  // GRANRHEO_DATA moves the directory, and what counts as inside it.
  ::setenv("GRANRHEO_DATA", "/elsewhere/granrheo-data", 1);
  EXPECT_EQ(granrheo::DataPathText("/elsewhere/granrheo-data/paper/constants.csv"), "data/paper/constants.csv");
  EXPECT_EQ(granrheo::DataPathText((data / "paper" / "constants.csv").string()),
            (data / "paper" / "constants.csv").string());
  ::unsetenv("GRANRHEO_DATA");
}
