#include "tools/batch_manifest.h"

#include <fmt/format.h>

#include <cstdint>
#include <fstream>
#include <map>

namespace umbra::tools {
namespace {

// FNV-1a (64 bit) of the arguments separated by a unit separator: the same job gives the same key on every
// machine and every run.
std::string JobKey(const std::vector<std::string>& args) {
  uint64_t h = 1469598103934665603ULL;
  auto mix = [&h](unsigned char c) {
    h ^= c;
    h *= 1099511628211ULL;
  };
  for (const std::string& a : args) {
    for (unsigned char c : a) mix(c);
    mix(0x1f);
  }
  return fmt::format("{:016x}", h);
}

}  // namespace

bool IsBatchCommand(const std::string& name) {
  return name == "simulate" || name == "reconstruct" || name == "diagnose";
}

Result<std::vector<std::string>> SplitJobLine(const std::string& line) {
  std::vector<std::string> args;
  std::string current;
  bool in_token = false, quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
      in_token = true;
    } else if (!quoted && (c == ' ' || c == '\t' || c == '\r')) {
      if (in_token) args.push_back(current);
      current.clear();
      in_token = false;
    } else if (!quoted && c == '#') {
      break;
    } else {
      current += c;
      in_token = true;
    }
  }
  if (quoted) return InvalidArgumentError("unterminated double quote");
  if (in_token) args.push_back(current);
  return args;
}

Result<std::vector<BatchJob>> ReadBatchManifest(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFoundError(fmt::format("--jobs {}: cannot open the job list", path));
  std::vector<BatchJob> jobs;
  std::map<std::string, int> out_lines;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    auto where = [&](const std::string& what) {
      return InvalidArgumentError(fmt::format("{}:{}: {}", path, line, what));
    };
    Result<std::vector<std::string>> args = SplitJobLine(text);
    if (!args.ok()) return where(args.status().message());
    if (args->empty()) continue;
    BatchJob job;
    job.line = line;
    job.args = std::move(*args);
    if (!IsBatchCommand(job.args[0]))
      return where(fmt::format("'{}' is not a batch command (simulate, reconstruct, diagnose)", job.args[0]));
    for (size_t i = 1; i < job.args.size(); ++i) {
      if (job.args[i] == "--out" && i + 1 < job.args.size()) job.out = job.args[i + 1];
      if (job.args[i].rfind("--out=", 0) == 0) job.out = job.args[i].substr(6);
    }
    if (job.out.empty()) return where("the job has no --out (batch needs each job's output)");
    if (auto [it, fresh] = out_lines.emplace(job.out, line); !fresh)
      return where(fmt::format("--out {} is also the output of line {}", job.out, it->second));
    job.key = JobKey(job.args);
    jobs.push_back(std::move(job));
  }
  if (in.bad()) return InternalError(fmt::format("--jobs {}: read error", path));
  if (jobs.empty()) return InvalidArgumentError(fmt::format("--jobs {}: the job list has no jobs", path));
  return jobs;
}

}  // namespace umbra::tools
