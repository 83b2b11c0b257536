// The one translation unit that holds Catch2's main (keeps the other test files quick to build),
// and the TSan selection guard: in a tree built without sanitizers (release, clang), a test case
// that starts a thread fails unless the tsan test preset (CMakePresets.json) selects it, or
// tests/tsan_unchecked.txt names it as knowingly left out. The tsan stage runs only the tests
// that preset selects by name, so a new threaded test outside it would never be race-checked and
// nothing would say so.
//
// Threads are counted where they all start, at pthread_create (std::thread, mms::ThreadPool,
// testing::run_concurrently): this executable defines it, so every call in the process binds to
// it, and it forwards to the C library's. Not under a sanitizer (MMS_THREAD_GUARD unset there):
// the sanitizers' runtimes intercept pthread_create themselves. The selection comes from
// tsan_selection.txt beside the executable (tests/CMakeLists.txt writes it from the preset at
// configure time; MMS_TSAN_SELECTION_FILE names another, for the guard's own test); without the
// file the guard does nothing.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#if defined(MMS_THREAD_GUARD)
#include <dlfcn.h>
#include <pthread.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace {

std::atomic<long> threads_started{0};

} // namespace

extern "C" int pthread_create(pthread_t* thread, const pthread_attr_t* attr, void* (*start)(void*), void* arg)
{
    using Create = int (*)(pthread_t*, const pthread_attr_t*, void* (*)(void*), void*);
    static const auto real = reinterpret_cast<Create>(dlsym(RTLD_NEXT, "pthread_create"));
    if (real == nullptr) {
        std::fputs("tests/main.cpp: dlsym(RTLD_NEXT, \"pthread_create\") found no pthread_create\n", stderr);
        std::abort();
    }
    const int rc = real(thread, attr, start, arg);
    if (rc == 0) threads_started.fetch_add(1, std::memory_order_relaxed);
    return rc;
}

namespace {

/// The tsan stage's selection: ctest's name filters, and the names knowingly left out.
struct TsanSelection {
    bool active = false;
    std::string prefix; // "area:", as ctest names this executable's tests (catch_discover_tests)
    std::string file;
    std::vector<std::regex> include, exclude, unchecked;

    [[nodiscard]] bool race_checked(const std::string& name) const
    {
        auto any = [&](const std::vector<std::regex>& rs) {
            for (const auto& r : rs)
                if (std::regex_search(name, r)) return true;
            return false;
        };
        return (include.empty() || any(include)) && !any(exclude);
    }
    [[nodiscard]] bool left_out_knowingly(const std::string& name) const
    {
        for (const auto& r : unchecked)
            if (std::regex_search(name, r)) return true;
        return false;
    }
};

TsanSelection load_selection()
{
    TsanSelection s;
    char exe[4096];
    const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0) return s;
    const std::string path(exe, static_cast<std::size_t>(n));
    const auto slash = path.rfind('/');
    const std::string dir = path.substr(0, slash), base = path.substr(slash + 1);
    if (base.rfind("test_", 0) != 0) return s;
    s.prefix = base.substr(5) + ":";
    const char* other = std::getenv("MMS_TSAN_SELECTION_FILE"); // the guard's own test
    s.file = other != nullptr && *other != '\0' ? std::string(other) : dir + "/tsan_selection.txt";
    std::ifstream in(s.file);
    if (!in) return s;
    // Lines "include|exclude|unchecked<TAB>regex"; ctest's and these regexes agree on the
    // syntax the presets use (anchors, groups, alternatives, ?, escaped punctuation).
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        const auto tab = line.find('\t');
        if (line.empty() || tab == std::string::npos) continue;
        const std::string kind = line.substr(0, tab), re = line.substr(tab + 1);
        try {
            auto& list = kind == "include" ? s.include : kind == "exclude" ? s.exclude : s.unchecked;
            list.emplace_back(re, std::regex::ECMAScript);
        } catch (const std::regex_error& e) {
            std::fprintf(stderr, "%s:%d: bad regex '%s': %s\n", s.file.c_str(), number, re.c_str(), e.what());
            std::exit(2);
        }
    }
    s.active = true;
    return s;
}

const TsanSelection& selection()
{
    static const TsanSelection s = load_selection();
    return s;
}

int violations = 0;

struct ThreadGuard : Catch::TestEventListenerBase {
    using TestEventListenerBase::TestEventListenerBase;
    long at_start = 0;

    void testCaseStarting(const Catch::TestCaseInfo& info) override
    {
        (void)info;
        at_start = threads_started.load(std::memory_order_relaxed);
    }

    void testCaseEnded(const Catch::TestCaseStats& stats) override
    {
        const long started = threads_started.load(std::memory_order_relaxed) - at_start;
        const TsanSelection& s = selection();
        if (started == 0 || !s.active) return;
        const std::string name = s.prefix + stats.testInfo.name;
        if (s.race_checked(name) || s.left_out_knowingly(name)) return;
        ++violations;
        std::fprintf(stderr,
                     "tsan selection guard: '%s' started %ld thread(s) but the tsan test preset "
                     "(CMakePresets.json, testPresets \"tsan\": %s) does not select it, so no stage "
                     "race-checks it: select it there (and build its program in the tsan build "
                     "preset), or name it in tests/tsan_unchecked.txt with the reason\n",
                     name.c_str(), started, s.file.c_str());
    }
};

} // namespace

CATCH_REGISTER_LISTENER(ThreadGuard)
#endif

int main(int argc, char* argv[])
{
    const int rc = Catch::Session().run(argc, argv);
#if defined(MMS_THREAD_GUARD)
    if (rc == 0 && violations > 0) return 1;
#endif
    return rc;
}
