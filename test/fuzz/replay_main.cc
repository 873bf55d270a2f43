// fuzz_replay TARGET PATH...: runs one fuzz target over files and the files of directories (seed
// corpora, kept crash inputs). Exit 0 when every input ran; a broken property aborts.
//   fuzz_replay --list    names every target

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test/fuzz/targets.h"

namespace {

int Usage() {
  std::fprintf(stderr,
               "usage: fuzz_replay TARGET PATH...   (files, or directories of files)\n"
               "       fuzz_replay --list\n");
  return 2;
}

bool RunFile(const dbhg::fuzz::Target& t, const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "fuzz_replay: cannot read %s\n", p.c_str());
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  const std::string bytes = text.str();
  t.run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    Usage();
    return 0;
  }
  if (argc == 2 && std::strcmp(argv[1], "--list") == 0) {
    for (const auto* t = dbhg::fuzz::Targets(); t->name != nullptr; ++t)
      std::printf("%s\n", t->name);
    return 0;
  }
  if (argc < 3) return Usage();
  const dbhg::fuzz::Target* target = dbhg::fuzz::FindTarget(argv[1]);
  if (target == nullptr) {
    std::fprintf(stderr, "fuzz_replay: no target '%s' (see --list)\n", argv[1]);
    return 2;
  }
  int inputs = 0;
  for (int i = 2; i < argc; ++i) {
    const std::filesystem::path p(argv[i]);
    std::error_code ec;
    if (std::filesystem::is_directory(p, ec)) {
      std::vector<std::filesystem::path> files;
      for (const auto& e : std::filesystem::recursive_directory_iterator(p)) {
        if (e.is_regular_file()) files.push_back(e.path());
      }
      std::sort(files.begin(), files.end());
      for (const auto& f : files) {
        if (!RunFile(*target, f)) return 2;
        ++inputs;
      }
    } else if (std::filesystem::is_regular_file(p, ec)) {
      if (!RunFile(*target, p)) return 2;
      ++inputs;
    } else {
      std::fprintf(stderr, "fuzz_replay: %s is neither a file nor a directory\n", argv[i]);
      return 2;
    }
  }
  std::printf("fuzz_replay: %s ran %d inputs\n", target->name, inputs);
  return inputs > 0 ? 0 : 1;
}
