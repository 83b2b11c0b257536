// Replays a fuzz target's seed corpus without libFuzzer: every file under the directories given
// on the command line goes once through LLVMFuzzerTestOneInput. The fuzzers themselves need clang
// and run only in test.sh's fuzz stage, near its end; this replay runs in every build (g++ release,
// ASan+UBSan, clang), so a change that breaks a target's invariant on a known input fails within
// minutes, with the file's name, instead of after the whole suite.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv)
{
    namespace fs = std::filesystem;
    std::vector<fs::path> files;
    for (int i = 1; i < argc; ++i) {
        std::error_code ec;
        if (!fs::is_directory(argv[i], ec)) {
            std::fprintf(stderr, "replay_corpus: %s is not a directory\n", argv[i]);
            return 2;
        }
        for (const auto& e : fs::recursive_directory_iterator(argv[i]))
            if (e.is_regular_file()) files.push_back(e.path());
    }
    if (files.empty()) {
        std::fprintf(stderr, "replay_corpus: no corpus file given\n");
        return 2;
    }
    std::sort(files.begin(), files.end()); // a stable order, so a failure names the same file twice
    for (const auto& f : files) {
        std::ifstream in(f, std::ios::binary);
        const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        // The file's name before the call: a trap or an escaping exception ends the process.
        std::printf("%s (%zu bytes)\n", f.c_str(), bytes.size());
        std::fflush(stdout);
        LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    }
    std::printf("replay_corpus: %zu inputs, none failed\n", files.size());
    return 0;
}
