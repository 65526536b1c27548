// The coordinator's job store (docs/processes.md#the-job-store): every job it dispatched, every
// task's payload and,
// once received, its verified result, in an SQLite database in the run directory
// (run_dir/jobs.sqlite, WAL, synchronous=FULL). A result is stored in its own transaction the
// moment it is accepted, so a coordinator killed at any point loses no finished task: after a
// restart the same job (same id, same spec, same payloads) is reopened and only the tasks
// without a result are dispatched again. A result is stored at most once (late duplicates of
// a task are ignored, counted).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

struct sqlite3;

namespace gtos::coord {

class JobStore {
 public:
  explicit JobStore(const std::filesystem::path& db_path);
  ~JobStore();
  JobStore(const JobStore&) = delete;
  JobStore& operator=(const JobStore&) = delete;

  // Creates the job with its tasks, or reopens it. Throws gtos::Error if a job of that id
  // exists with another kind, spec or payloads (the run directory belongs to another config).
  void OpenJob(const std::string& job_id, const std::string& kind, const std::string& spec,
               const std::vector<std::string>& payloads);
  // Stored results of a job by task id.
  std::map<std::uint32_t, std::string> Results(const std::string& job_id, std::uint32_t num_tasks) const;
  // Stores the result unless one is stored; true if it was stored now.
  bool StoreResult(const std::string& job_id, std::uint32_t task_id, const std::string& result,
                   const std::string& sha256, const std::string& worker, std::uint32_t attempt);
  void RecordAttempt(const std::string& job_id, std::uint32_t task_id);
  void RecordFailure(const std::string& job_id, std::uint32_t task_id, const std::string& reason);
  void SetJobState(const std::string& job_id, const std::string& state);
  std::optional<std::string> JobState(const std::string& job_id) const;
  std::int64_t CountResults(const std::string& job_id) const;
  // Rows in the results table for this job (== CountResults unless something stored twice).
  std::int64_t CountResultRows(const std::string& job_id) const;

  const std::filesystem::path& path() const { return path_; }

 private:
  void Exec(const std::string& sql) const;
  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
};

}  // namespace gtos::coord
