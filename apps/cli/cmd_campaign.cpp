// lbmpc campaign: many simulated flights on a Dask cluster (docs/campaigns.md). The runner is the
// Python package lbmpc.campaign (Dask is Python); this command replaces itself with
// `python3 -m lbmpc.campaign ARGS...`, the package this executable was built with first on
// PYTHONPATH, so Ctrl-C, the progress bar and the exit code are the runner's own.
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"

namespace lbmpc::cli {

int run_campaign(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::vector<std::string> candidates;
#ifdef LBMPC_PYTHON_DIR_BUILD
  // The build tree's package when this is the build tree's executable, else the installed one.
  if (!ec && fs::equivalent(exe.parent_path(), LBMPC_BINARY_DIR, ec)) candidates.emplace_back(LBMPC_PYTHON_DIR_BUILD);
  candidates.emplace_back(LBMPC_PYTHON_DIR_INSTALLED);
#endif
  std::string python_path;
  for (const std::string& dir : candidates)
    if (fs::exists(fs::path(dir) / "lbmpc" / "campaign" / "__main__.py", ec)) {
      python_path = dir;
      break;
    }
  if (!python_path.empty()) {
    if (const char* old = std::getenv("PYTHONPATH"); old != nullptr && *old != '\0') python_path += ":" + std::string(old);
    setenv("PYTHONPATH", python_path.c_str(), 1);
  }
  // Debian's interpreter has python3-distributed and python3-pandas; a pyenv python3 first on PATH may not.
  const char* python = std::getenv("LBMPC_PYTHON");
  if (python == nullptr || *python == '\0') python = fs::exists("/usr/bin/python3", ec) ? "/usr/bin/python3" : "python3";
  std::vector<char*> args;
  args.push_back(const_cast<char*>(python));
  args.push_back(const_cast<char*>("-m"));
  args.push_back(const_cast<char*>("lbmpc.campaign"));
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  execvp(python, args.data());
  std::cerr << "lbmpc campaign: cannot run " << python << " (" << std::strerror(errno)
            << "); the campaign runner is the Python package lbmpc.campaign (docs/campaigns.md)\n";
  return kExitInternal;
}

}  // namespace lbmpc::cli
