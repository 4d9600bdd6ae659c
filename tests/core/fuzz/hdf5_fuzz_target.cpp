#include "tests/core/fuzz/hdf5_fuzz_target.h"

#include <dlfcn.h>
#include <execinfo.h>
#include <poll.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <ucontext.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>

#include "core/capture_io.h"
#include "core/volume_io.h"

#if defined(__SANITIZE_ADDRESS__)
#define UMBRA_FUZZ_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define UMBRA_FUZZ_ASAN 1
#endif
#endif

// libFuzzer's coverage counters (clang's inline 8-bit counters, in this section; absent in other builds).
// The child's are copied back to the parent, so the fuzzer sees what the read in the child covered.
extern "C" __attribute__((weak)) std::uint8_t __start___sancov_cntrs[];
extern "C" __attribute__((weak)) std::uint8_t __stop___sancov_cntrs[];
// AddressSanitizer's hooks for its report text and for every allocation, and its symbolizer (absent
// without ASan).
extern "C" __attribute__((weak)) void __asan_set_error_report_callback(void (*callback)(const char*));
extern "C" __attribute__((weak)) int __sanitizer_install_malloc_and_free_hooks(
    void (*malloc_hook)(const volatile void*, size_t), void (*free_hook)(const volatile void*));
extern "C" __attribute__((weak)) void __sanitizer_symbolize_pc(void* pc, const char* format, char* out,
                                                               size_t out_size);

namespace umbra::fuzz {

namespace {

// The child's exit codes (anything else, or a signal, is Umbra's fault).
constexpr int kExitRead = 40;
constexpr int kExitRefused = 41;
constexpr int kExitLibraryFault = 42;
constexpr int kExitUmbraFault = 43;

// The child's memory bound: without ASan (which reserves terabytes of shadow) its address space, with ASan
// the size of one allocation (OnMalloc). A reader allocating from a declared size beyond what a small file
// can hold dies of it and is reported.
constexpr rlim_t kChildAddressSpace = rlim_t{1} << 30;

int g_report_fd = -1;
std::uint8_t* g_shared_counters = nullptr;  // MAP_SHARED, the size of the counters section

size_t CountersSize() {
  return __start___sancov_cntrs != nullptr && __stop___sancov_cntrs != nullptr
             ? static_cast<size_t>(__stop___sancov_cntrs - __start___sancov_cntrs)
             : 0;
}

// The child's last act before a clean exit.
void ShareCoverage() {
  if (g_shared_counters != nullptr) std::memcpy(g_shared_counters, __start___sancov_cntrs, CountersSize());
}
const void* g_umbra_base = nullptr;  // the binary holding Umbra's code (its libraries are static)

void Report(const char* text) {
  if (g_report_fd >= 0 && write(g_report_fd, text, std::strlen(text)) < 0) _exit(kExitUmbraFault + 1);
}

enum class Owner { kUmbra, kHdf5, kOther };

Owner OwnerOf(const void* pc) {
  Dl_info info;
  if (dladdr(pc, &info) == 0) return Owner::kOther;
  if (info.dli_fname != nullptr && std::strstr(info.dli_fname, "libhdf5") != nullptr) return Owner::kHdf5;
  return info.dli_fbase == g_umbra_base ? Owner::kUmbra : Owner::kOther;
}

const void* InterruptedPc(void* context) {
  const auto* uc = static_cast<const ucontext_t*>(context);
#if defined(__x86_64__)
  return reinterpret_cast<const void*>(uc->uc_mcontext.gregs[REG_RIP]);
#elif defined(__aarch64__)
  return reinterpret_cast<const void*>(uc->uc_mcontext.pc);
#else
  (void)uc;
  return nullptr;
#endif
}

// See RunInChild: the interrupted instruction, then its callers: the frames below the one the unwinder
// reports at the interrupted instruction (those above it are this handler's).
Owner Culprit(void* context) {
  const auto pc = reinterpret_cast<std::uintptr_t>(InterruptedPc(context));
  Owner owner = OwnerOf(reinterpret_cast<const void*>(pc));
  void* frames[128];
  const int n = backtrace(frames, 128);
  int first = n;
  for (int i = 0; i < n && first == n; ++i) {
    const auto f = reinterpret_cast<std::uintptr_t>(frames[i]);
    if (f + 1 >= pc && f <= pc + 1) first = i;
  }
  for (int i = first; i < n && owner == Owner::kOther; ++i) owner = OwnerOf(frames[i]);
  return owner == Owner::kHdf5 ? Owner::kHdf5 : Owner::kUmbra;
}

void OnFault(int sig, siginfo_t*, void* context) {
  if (Culprit(context) == Owner::kHdf5) {
    Report(sig == SIGALRM ? "hang inside libhdf5" : "signal inside libhdf5: ");
    if (sig != SIGALRM) Report(strsignal(sig));
    ShareCoverage();
    _exit(kExitLibraryFault);
  }
  Report(sig == SIGALRM ? "hang in Umbra's code" : "signal in Umbra's code: ");
  if (sig != SIGALRM) Report(strsignal(sig));
  signal(sig, SIG_DFL);
  raise(sig == SIGALRM ? SIGKILL : sig);
}

// An AddressSanitizer report (an out-of-bounds access in an interceptor such as strdup or memcpy, which
// libhdf5 calls uninstrumented): the first frame of its first stack that is libhdf5's or Umbra's decides.
void OnAsanReport(const char* report) {
  const char* line = std::strstr(report, "    #0 ");
  while (line != nullptr && std::strncmp(line, "    #", 5) == 0) {
    const char* end = std::strchr(line, '\n');
    const std::string frame(line, end != nullptr ? static_cast<size_t>(end - line) : std::strlen(line));
    if (frame.find("libhdf5") != std::string::npos) {
      Report("AddressSanitizer report inside libhdf5: ");
      Report(frame.c_str());
      _exit(kExitLibraryFault);
    }
    if (frame.find("umbra::") != std::string::npos) return;  // Umbra's: ASan goes on to end the child
    line = end != nullptr ? end + 1 : nullptr;
  }
}

// With ASan (no address-space limit): an allocation beyond the same bound ends the child; the first frame
// naming an Umbra function or lying in libhdf5 says whose.
void OnMalloc(const volatile void*, size_t size) {
  if (size <= kChildAddressSpace) return;
  void* frames[64];
  const int n = backtrace(frames, 64);
  for (int i = 0; i < n; ++i) {
    char frame[512] = "";
    __sanitizer_symbolize_pc(frames[i], "%f %m", frame, sizeof frame);
    if (std::strstr(frame, "umbra::") != nullptr) break;
    if (std::strstr(frame, "libhdf5") != nullptr) {
      Report("allocation beyond the bound inside libhdf5");
      ShareCoverage();
      _exit(kExitLibraryFault);
    }
  }
  Report("allocation beyond the bound in Umbra's code");
  _exit(kExitUmbraFault);
}

[[noreturn]] void RunChild(const std::function<bool()>& work, unsigned seconds) {
  static char alternate_stack[1 << 16];  // a stack overflow inside libhdf5's recursion still reports
  stack_t ss{};
  ss.ss_sp = alternate_stack;
  ss.ss_size = sizeof alternate_stack;
  sigaltstack(&ss, nullptr);
  struct sigaction sa {};
  sa.sa_sigaction = OnFault;
  sa.sa_flags = SA_SIGINFO | SA_ONSTACK;
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGALRM}) sigaction(sig, &sa, nullptr);
  if (__asan_set_error_report_callback != nullptr) __asan_set_error_report_callback(OnAsanReport);
  if (__sanitizer_install_malloc_and_free_hooks != nullptr && __sanitizer_symbolize_pc != nullptr)
    __sanitizer_install_malloc_and_free_hooks(OnMalloc, nullptr);
  void* warm[4];
  backtrace(warm, 4);  // loads the unwinder now, not inside a signal handler
#ifndef UMBRA_FUZZ_ASAN
  const rlimit limit{kChildAddressSpace, kChildAddressSpace};
  setrlimit(RLIMIT_AS, &limit);
#endif
  alarm(seconds);
  const bool refused = work();
  ShareCoverage();
  _exit(refused ? kExitRefused : kExitRead);
}

// An error must be one line naming the file.
void CheckWellFormed(const Status& s, const std::string& name) {
  if (!s.ok() && (s.message().find(name) == std::string::npos || s.message().find('\n') != std::string::npos))
    EndChildWithUmbraFault("bad error message: " + s.message());
}

}  // namespace

void EndChildWithUmbraFault(const std::string& what) {
  Report(what.c_str());
  _exit(kExitUmbraFault);
}

ChildReport RunInChild(const std::function<bool()>& work, unsigned seconds) {
  Dl_info self;
  if (dladdr(reinterpret_cast<void*>(&RunInChild), &self) != 0) g_umbra_base = self.dli_fbase;
  ChildReport report;
  int fds[2];
  if (pipe(fds) != 0) return {ChildOutcome::kUmbraFault, false, "pipe failed"};
  const size_t counters = CountersSize();
  void* shared = counters == 0
                     ? MAP_FAILED
                     : mmap(nullptr, counters, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  g_shared_counters = shared == MAP_FAILED ? nullptr : static_cast<std::uint8_t*>(shared);
  if (g_shared_counters != nullptr) std::memcpy(g_shared_counters, __start___sancov_cntrs, counters);
  std::fflush(nullptr);
  const pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    g_report_fd = fds[1];
    RunChild(work, seconds);
  }
  close(fds[1]);
  if (child < 0) {
    close(fds[0]);
    if (g_shared_counters != nullptr) munmap(g_shared_counters, counters);
    g_shared_counters = nullptr;
    return {ChildOutcome::kUmbraFault, false, "fork failed"};
  }
  // The child's message, until it exits (its end of the pipe closes) or overruns its own alarm. The
  // calls are retried when a signal interrupts them (libFuzzer's timeout timer, for one).
  pollfd pfd{fds[0], POLLIN, 0};
  char buffer[512];
  for (;;) {
    const int ready = poll(&pfd, 1, static_cast<int>(seconds + 5) * 1000);
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) {
      kill(child, SIGKILL);
      report.detail += " (did not stop)";
    }
    const ssize_t n = ready > 0 ? read(fds[0], buffer, sizeof buffer) : 0;
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    report.detail.append(buffer, static_cast<size_t>(n));
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (g_shared_counters != nullptr) {
    std::memcpy(__start___sancov_cntrs, g_shared_counters, counters);
    munmap(g_shared_counters, counters);
    g_shared_counters = nullptr;
  }
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == kExitRead || code == kExitRefused) {
    report.refused = code == kExitRefused;
  } else if (code == kExitLibraryFault) {
    report.outcome = ChildOutcome::kLibraryFault;
  } else {
    report.outcome = ChildOutcome::kUmbraFault;
    if (WIFSIGNALED(status))
      report.detail += std::string(" (killed by ") + strsignal(WTERMSIG(status)) + ")";
    else
      report.detail += " (exit code " + std::to_string(code) + ")";
  }
  return report;
}

ChildReport ReadHdf5InChild(const std::uint8_t* data, size_t size, unsigned seconds) {
  const std::string name = "umbra-fuzz-h5-" + std::to_string(getpid());
  const std::string path = "/tmp/" + name + ".h5";
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  const ChildReport report = RunInChild(
      [&] {
        const Status capture = ReadCapture(path).status();
        const Status volume = ReadVolume(path).status();
        CheckWellFormed(capture, name);
        CheckWellFormed(volume, name);
        return !capture.ok() && !volume.ok();
      },
      seconds);
  std::remove(path.c_str());
  return report;
}

}  // namespace umbra::fuzz
