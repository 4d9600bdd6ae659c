// `umbra batch --jobs FILE`: many simulate / reconstruct / diagnose jobs (tools/batch_manifest.h), spread
// over the MPI ranks when started by mpirun or srun (core/parallel_session.h), one after the other
// otherwise. Each job runs in this process with the command's own code and its own atomic writes; a job
// that fails is reported and the others go on; a finished job leaves a marker (STATE/KEY.done, KEY a hash
// of its arguments) so a rerun skips it while its output exists. Rank 0 decides what is left to do; the
// pending jobs go round-robin to the ranks (job k to rank k mod size); at the end rank 0 prints the summary.
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <new>

#include "core/atomic_file.h"
#include "core/communicator.h"
#include "tools/batch_manifest.h"
#include "tools/command.h"

namespace umbra::tools {
namespace {

// A job's command with its options parsed.
struct ParsedJob {
  CLI::App app{"umbra"};
  CommonFlags flags;
  std::unique_ptr<Command> command;
};

Result<std::unique_ptr<ParsedJob>> ParseJob(const BatchJob& job, const std::string& manifest) {
  auto parsed = std::make_unique<ParsedJob>();
  const std::string& name = job.args[0];
  parsed->command = name == "simulate"      ? MakeSimulateCommand()
                    : name == "reconstruct" ? MakeReconstructCommand()
                                            : MakeDiagnoseCommand();
  CLI::App* sub = parsed->app.add_subcommand(name);
  sub->add_flag("--json", parsed->flags.json);
  sub->add_flag("-q,--quiet", parsed->flags.quiet);
  parsed->command->Setup(*sub);
  // The batch decides which jobs run (those without a finished marker), so a job that runs replaces what an
  // earlier, unfinished or edited run of it left: every job runs with --force.
  std::vector<std::string> args = job.args;
  if (std::find(args.begin(), args.end(), "--force") == args.end()) args.push_back("--force");
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 parses from the back
  try {
    parsed->app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return InvalidArgumentError(fmt::format("{}:{}: {}: {}", manifest, job.line, name, e.what()));
  }
  parsed->flags.quiet = true;  // no progress bars from the jobs of a batch
  return parsed;
}

// The job's summary lines go to stderr while it runs, so stdout holds only the batch summary.
class StdoutToStderr {
 public:
  StdoutToStderr() {
    std::fflush(stdout);
    saved_ = dup(STDOUT_FILENO);
    dup2(STDERR_FILENO, STDOUT_FILENO);
  }
  ~StdoutToStderr() {
    std::fflush(stdout);
    dup2(saved_, STDOUT_FILENO);
    close(saved_);
  }

 private:
  int saved_ = -1;
};

Status RunJob(const BatchJob& job, const std::string& manifest) {
  Result<std::unique_ptr<ParsedJob>> parsed = ParseJob(job, manifest);
  if (!parsed.ok()) return parsed.status();
  StdoutToStderr redirect;
  try {
    return (*parsed)->command->Run((*parsed)->flags);
  } catch (const std::bad_alloc&) {
    return Status(StatusCode::kInternal, "out of memory (std::bad_alloc)");
  } catch (const std::exception& e) {
    return InternalError(e.what());
  }
}

// Every rank's string, in rank order, on every rank.
std::vector<std::string> AllGatherStrings(Communicator& comm, const std::string& local) {
  std::vector<uint64_t> sizes(comm.size());
  const uint64_t mine = local.size();
  comm.AllGatherBytes(&mine, std::vector<size_t>(comm.size(), sizeof(uint64_t)), sizes.data());
  std::vector<size_t> bytes(sizes.begin(), sizes.end());
  size_t total = 0;
  for (size_t b : bytes) total += b;
  std::string all(total, '\0');
  comm.AllGatherBytes(local.data(), bytes, all.data());
  std::vector<std::string> out;
  size_t at = 0;
  for (size_t b : bytes) out.push_back(all.substr(at, b)), at += b;
  return out;
}

std::string JoinArgs(const std::vector<std::string>& args) {
  std::string s = "umbra";
  for (const std::string& a : args) s += " " + a;
  return s;
}

class BatchCommand : public Command {
 public:
  void Setup(CLI::App& sub) override {
    sub.add_option("--jobs", jobs_,
                   "job list: one umbra command per line without 'umbra' (simulate, reconstruct or "
                   "diagnose, each with --out); '#' comments; \"quotes\" keep spaces")
        ->required();
    sub.add_option("--state", state_, "folder of the finished-job markers (default: JOBS.state)");
    sub.add_flag("--rerun", rerun_, "run every job again, finished or not");
    sub.footer(
        "Under mpirun / srun the jobs are spread over the ranks (job k of those left to rank k mod size);\n"
        "without MPI they run one after the other. A failed job does not stop the others; the exit code\n"
        "is 1 when any failed. A rerun skips the jobs whose marker and --out exist (docs/scaling.md).");
  }

  Status Run(const CommonFlags& flags) override {
    namespace fs = std::filesystem;
    const auto t0 = std::chrono::steady_clock::now();
    Communicator& comm = DefaultCommunicator();
    const std::string state = state_.empty() ? jobs_ + ".state" : state_;
    auto marker = [&](const BatchJob& job) { return (fs::path(state) / (job.key + ".done")).string(); };

    // Every rank reads and checks the list; rank 0 also looks at what is finished (one view of the file
    // system). All learn whether every rank got this far before any job runs, so a rank that cannot read
    // the list stops the batch instead of leaving the others waiting for it.
    std::vector<char> finished;
    Result<std::vector<BatchJob>> jobs = Prepare(comm, state, marker, &finished);
    const std::vector<std::string> errors = AllGatherStrings(comm, jobs.ok() ? "" : jobs.status().message());
    for (int r = 0; r < comm.size(); ++r) {
      if (errors[r].empty()) continue;
      if (!comm.is_root()) return Status::Ok();  // rank 0 reports it
      return InvalidArgumentError(r == 0 ? errors[r] : fmt::format("rank {}: {}", r, errors[r]));
    }
    const int n = static_cast<int>(jobs->size());
    std::vector<size_t> bytes(comm.size(), 0);
    bytes[0] = static_cast<size_t>(n);  // rank 0's flags, sent to all
    std::vector<char> decided(n);
    comm.AllGatherBytes(finished.data(), bytes, decided.data());

    nlohmann::json results = nlohmann::json::array();
    {
      LocalCommunicator alone;  // a job runs on one rank: its renders and writes are its own
      ScopedDefaultCommunicator scope(&alone);
      int pending = 0;
      for (int i = 0; i < n; ++i) {
        if (decided[i]) continue;
        if (pending++ % comm.size() != comm.rank()) continue;
        const BatchJob& job = (*jobs)[i];
        const auto tj = std::chrono::steady_clock::now();
        Status status = RunJob(job, jobs_);
        if (status.ok()) status = WriteBytesAtomically(marker(job), JoinArgs(job.args) + "\n");
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tj).count();
        if (!status.ok())
          std::fprintf(stderr, "batch: %s:%d failed: %s\n", jobs_.c_str(), job.line,
                       status.message().c_str());
        else if (!flags.quiet)
          std::fprintf(stderr, "batch: %s:%d ok (%.1f s, rank %d): %s\n", jobs_.c_str(), job.line, seconds,
                       comm.rank(), job.out.c_str());
        results.push_back({{"index", i},
                           {"ok", status.ok()},
                           {"seconds", seconds},
                           {"rank", comm.rank()},
                           {"error", status.ok() ? "" : status.message()}});
      }
    }

    const std::vector<std::string> all = AllGatherStrings(comm, results.dump());
    if (!comm.is_root()) return Status::Ok();
    int ok = 0, failed = 0, skipped = 0;
    for (char d : decided) skipped += d;
    nlohmann::json failures = nlohmann::json::array();
    double job_seconds = 0;
    for (const std::string& text : all)
      for (const nlohmann::json& r : nlohmann::json::parse(text)) {
        job_seconds += r["seconds"].get<double>();
        if (r["ok"].get<bool>()) {
          ++ok;
          continue;
        }
        ++failed;
        const BatchJob& job = (*jobs)[r["index"].get<int>()];
        failures.push_back({{"line", job.line}, {"out", job.out}, {"error", r["error"]}});
      }
    nlohmann::json summary = {
        {"jobs", n},
        {"ok", ok},
        {"failed", failed},
        {"skipped", skipped},
        {"ranks", comm.size()},
        {"state", state},
        {"timings_s",
         {{"total", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()},
          {"jobs", job_seconds}}},
    };
    if (failed > 0) summary["failures"] = failures;
    PrintSummary(summary, flags);
    if (failed > 0) return InternalError(fmt::format("{} of {} jobs failed (listed above)", failed, n));
    return Status::Ok();
  }

 private:
  // The checked job list, and on rank 0 which jobs are finished (their marker and output exist).
  template <typename Marker>
  Result<std::vector<BatchJob>> Prepare(Communicator& comm, const std::string& state, const Marker& marker,
                                        std::vector<char>* finished) const {
    namespace fs = std::filesystem;
    Result<std::vector<BatchJob>> jobs = ReadBatchManifest(jobs_);
    if (!jobs.ok()) return jobs.status();
    for (const BatchJob& job : *jobs) {  // every job parses before any runs
      Result<std::unique_ptr<ParsedJob>> parsed = ParseJob(job, jobs_);
      if (!parsed.ok()) return parsed.status();
    }
    finished->assign(jobs->size(), 0);
    if (!comm.is_root()) return jobs;
    std::error_code ec;
    fs::create_directories(state, ec);
    if (ec || !fs::is_directory(state))
      return InvalidArgumentError(fmt::format("--state {}: cannot create the folder", state));
    for (size_t i = 0; i < jobs->size(); ++i)
      (*finished)[i] = !rerun_ && fs::exists(marker((*jobs)[i])) && fs::exists((*jobs)[i].out);
    return jobs;
  }

  std::string jobs_, state_;
  bool rerun_ = false;
};

}  // namespace

std::unique_ptr<Command> MakeBatchCommand() { return std::make_unique<BatchCommand>(); }

}  // namespace umbra::tools
