// Helpers shared by kiln's tests.
#pragma once

#include <sys/wait.h>
#include <unistd.h>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace kiln::test {

inline std::filesystem::path source_dir() { return KILN_SOURCE_DIR; }
inline std::filesystem::path shared_scenes() { return KILN_SHARED_SCENES; }

// Skips the calling test, with a message saying why, when ../shared/scenes is not beside the checkout.
#define KILN_REQUIRE_SHARED_SCENES()                                                               \
  do {                                                                                             \
    if (!std::filesystem::is_directory(::kiln::test::shared_scenes()))                             \
      GTEST_SKIP() << "needs the shared test scenes at " << ::kiln::test::shared_scenes().string() \
                   << " (../shared/scenes beside the checkout), which is absent here";             \
  } while (0)

// A fresh directory under the system temp dir, removed when the object goes.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "kiln-test-XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A GoogleTest parameter name from any text: letters and digits kept, the rest '_'.
inline std::string param_name(std::string text) {
  for (char& c : text)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return text;
}

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs the kiln executable with `args` (already shell-quoted where needed); `env`, when given, is put
// before it ("NAME=value ...", quoted likewise).
inline RunResult run_kiln(const std::string& args, const std::string& env = "") {
  TempDir dir;
  auto out = dir.path() / "out", err = dir.path() / "err";
  std::string cmd = (env.empty() ? "" : "env " + env + " ") + "'" + KILN_EXE + "' " + args + " >'" + out.string() +
                    "' 2>'" + err.string() + "'";
  int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

}  // namespace kiln::test
