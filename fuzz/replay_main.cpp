// Runs a fuzz target on saved inputs, without libFuzzer: every file named on the command line, and every
// file under every directory named. Used by the default test suite to replay the seed corpus and the
// inputs kept in fuzz/regressions/ (edge cases, and every fixed finding) with the ordinary compiler.
// `--every N` before directories replays only every N-th of their files, in name order (the sanitized
// build's seed corpus, fuzz/CMakeLists.txt); `--every 1` after it takes all again.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

void replay_file(const std::filesystem::path& path) {
  std::ifstream stream(path, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(stream)), std::istreambuf_iterator<char>());
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

}  // namespace

int main(int argc, char** argv) {
  int replayed = 0, every = 1;
  for (int a = 1; a < argc; ++a) {
    if (std::string(argv[a]) == "--every" && a + 1 < argc) {
      every = std::max(1, std::stoi(argv[++a]));
      continue;
    }
    const std::filesystem::path path(argv[a]);
    if (!std::filesystem::exists(path)) {
      std::fprintf(stderr, "replay: %s does not exist\n", argv[a]);
      return 2;
    }
    if (!std::filesystem::is_directory(path)) {
      replay_file(path);
      ++replayed;
      continue;
    }
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(path))
      if (entry.is_regular_file()) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    for (std::size_t i = 0; i < files.size(); i += static_cast<std::size_t>(every)) {
      replay_file(files[i]);
      ++replayed;
    }
  }
  std::printf("replayed %d inputs\n", replayed);
  return replayed > 0 ? 0 : 1;
}
