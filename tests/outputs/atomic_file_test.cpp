// Durable rewrites: a reader sees the old or the new file, never a torn one, and a writer
// killed at any moment leaves a valid file holding every roadwork it had reported written.
#include <csignal>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <roadwork/output_file.h>
#include "finished_roadworks_file.h"
#include "test_dir.h"

using outputs_test::slurp;
using outputs_test::TempDir;
using roadwork::write_file_atomically;

TEST(AtomicFile, ReplacesTheFileAndLeavesNoTemporary) {
  TempDir dir;
  const std::string path = dir.file("a.json");
  ASSERT_TRUE(write_file_atomically(path, "first").is_ok());
  ASSERT_TRUE(write_file_atomically(path, "second, longer").is_ok());
  EXPECT_EQ(slurp(path), "second, longer");
  EXPECT_EQ(dir.listing(), "a.json ");
}

TEST(AtomicFile, OpenReadersKeepTheOldVersion) {
  TempDir dir;
  const std::string path = dir.file("a.json");
  ASSERT_TRUE(write_file_atomically(path, "old contents").is_ok());
  const int fd = ::open(path.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  ASSERT_TRUE(write_file_atomically(path, "new").is_ok());
  // An in-place rewrite would show "new" (or a mix) through the old descriptor.
  char buf[64] = {};
  const ssize_t n = ::read(fd, buf, sizeof buf - 1);
  ::close(fd);
  EXPECT_EQ(std::string(buf, n > 0 ? static_cast<size_t>(n) : 0), "old contents");
  EXPECT_EQ(slurp(path), "new");
}

TEST(AtomicFile, MissingFolderIsAnErrorNamingThePath) {
  TempDir dir;
  const roadwork::Status st = write_file_atomically(dir.file("no/such/a.json"), "x");
  EXPECT_FALSE(st.is_ok());
  EXPECT_NE(st.message().find(dir.file("no/such/")), std::string::npos) << st.message();
}

TEST(AtomicFile, KilledWriterNeverLosesAReportedRoadwork) {
  TempDir dir;
  const std::string path = dir.file("roadworks.geojson");
  int pipe_fd[2];
  ASSERT_EQ(::pipe(pipe_fd), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipe_fd[0]);
    roadwork::outputs::FinishedRoadworksFile file(path, {});
    if (!file.open().is_ok()) ::_exit(3);
    for (std::uint64_t id = 1;; ++id) {
      roadwork::Roadwork rw;
      rw.id = id;
      rw.has_origin = true;
      rw.origin.latitude = 52.45;
      rw.origin.longitude = 13.29;
      const double x = 50.0 * static_cast<double>(id);
      rw.outline_world = {{x, 0}, {x + 20, 0}, {x + 20, 2}, {x, 2}};
      rw.hull_world = rw.outline_world;
      if (!file.add(rw).is_ok()) ::_exit(4);
      const std::uint32_t done = static_cast<std::uint32_t>(id);
      if (::write(pipe_fd[1], &done, sizeof done) != sizeof done) ::_exit(5);
    }
  }
  ::close(pipe_fd[1]);
  // Kill the writer somewhere inside its 25th rewrite or later.
  std::uint32_t reported = 0, v = 0;
  while (reported < 24 && ::read(pipe_fd[0], &v, sizeof v) == sizeof v) reported = v;
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  while (::read(pipe_fd[0], &v, sizeof v) == sizeof v) reported = v;
  ::close(pipe_fd[0]);
  ASSERT_TRUE(WIFSIGNALED(status)) << "writer ended on its own with status " << status;

  const auto doc = nlohmann::json::parse(slurp(path));  // throws (fails the test) if torn
  ASSERT_GE(reported, 24u);
  const size_t written = doc["features"].size() / 2;
  EXPECT_GE(written, reported);
  EXPECT_LE(written, reported + 1u);  // at most the one being added when killed
  for (size_t i = 0; i < doc["features"].size(); ++i)
    EXPECT_EQ(doc["features"][i]["properties"]["roadwork_id"], i / 2 + 1);
}
