// The coordinator's job store (docs/processes.md#the-job-store): every job it dispatched, every
// task's payload and,
// once received, its verified result, in an SQLite database in the run directory
// (run_dir/jobs.sqlite, WAL, synchronous=FULL). A result is stored in its own transaction the
// moment it is accepted, so a coordinator killed at any point loses no finished task: after a
// restart the same job (same id, same inputs) is reopened and only the tasks without a result
// are dispatched again. A result is stored at most once (late duplicates of a task are
// ignored, counted).
//
// Results are keyed by what they are a function of (issue 25): the job's inputs key is the
// SHA-256 of the results-semantics version of the build (jobs::kResultsSemanticsVersion), the
// task kind, the spec (the run's config section), every asset's name and content hash (the
// track's files, the population, the dataset, ...) and the task payloads. A job reopened with
// another key — a track file, the population or the build's semantics changed between start
// and resume — has its stored results discarded (OpenJob says what changed) and is computed
// again; no result is ever reused across inputs. Each stored result carries a seal, the SHA-256
// of (inputs key, task id, SHA-256 of the result), checked on resume: a result edited in the
// database, moved to another task or job, or stored under other inputs is refused. (A seal is
// not a signature: whoever may write the run directory can forge one; it catches edits, not
// a deliberate forger.)
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/jobs/job.h"

struct sqlite3;

namespace gtos::coord {

// What OpenJob found for a job id.
struct OpenedJob {
  bool existed = false;          // the job was stored before (a resume)
  bool recomputed = false;       // ... with other inputs: its stored results were discarded
  std::string changed;           // what differed, for the log ("asset 'track/X/X_raceline.csv' changed", ...)
  std::int64_t discarded = 0;    // stored results discarded
};

class JobStore {
 public:
  explicit JobStore(const std::filesystem::path& db_path);
  ~JobStore();
  JobStore(const JobStore&) = delete;
  JobStore& operator=(const JobStore&) = delete;

  // Refuses, before anything is written, a job store path that is not a regular SQLite file
  // when it exists: a directory, a symbolic link (a loop included), a FIFO or device, a file
  // that is not an SQLite database. One line naming the file and the fix.
  static void CheckPath(const std::filesystem::path& db_path);

  // Creates the job with its tasks, or reopens it; a job of that id stored with another inputs
  // key (see above) is replaced, its results discarded.
  OpenedJob OpenJob(const jobs::JobSpec& job, const std::vector<std::string>& payloads);
  // Stored results of a job by task id, each checked against its SHA-256 and its seal; throws
  // gtos::Error naming the store for a damaged or edited row.
  std::map<std::uint32_t, std::string> Results(const std::string& job_id, std::uint32_t num_tasks) const;
  // Leases recorded so far per task (attempt numbers go on from there after a restart).
  std::map<std::uint32_t, std::uint32_t> Attempts(const std::string& job_id) const;
  // Stores the result unless one is stored; true if it was stored now. The job must be open.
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
  std::string InputsKey(const std::string& job_id) const;
  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
  std::map<std::string, std::string> inputs_;  // job id -> inputs key of the jobs opened here
};

// The seal of a stored result (see above).
std::string ResultSeal(const std::string& inputs_key, std::uint32_t task_id, const std::string& result_sha256);

}  // namespace gtos::coord
