#include "coordinator/job_store.h"

#include <sqlite3.h>

#include <cstdint>
#include <cstdio>

#include "common/core/error.h"
#include "common/io/sha256.h"

namespace gtos::coord {
namespace {

// A prepared statement, finalized on scope exit; errors name the database file.
class Stmt {
 public:
  Stmt(sqlite3* db, const std::string& sql, const std::string& where) : db_(db), where_(where) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s_, nullptr) != SQLITE_OK) Fail("prepare");
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  Stmt& Text(int i, const std::string& v) {
    sqlite3_bind_text(s_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& Blob(int i, const std::string& v) {
    sqlite3_bind_blob(s_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& Int(int i, std::int64_t v) {
    sqlite3_bind_int64(s_, i, v);
    return *this;
  }
  bool Step() {  // true: a row
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    Fail("step");
  }
  std::int64_t ColInt(int i) const { return sqlite3_column_int64(s_, i); }
  std::string ColText(int i) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(s_, i));
    return p != nullptr ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(s_, i))) : std::string();
  }
  std::string ColBlob(int i) const {
    const auto* p = static_cast<const char*>(sqlite3_column_blob(s_, i));
    return p != nullptr ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(s_, i))) : std::string();
  }

 private:
  [[noreturn]] void Fail(const char* what) const {
    if (sqlite3_errcode(db_) == SQLITE_FULL) {
      throw Error(where_ + ": no space left on device (SQLite " + what + ": " + sqlite3_errmsg(db_) +
                  "; free space on that file system, then run the same command again: the run resumes)");
    }
    throw Error(where_ + ": SQLite " + what + " failed: " + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
  std::string where_;
};

// Version 2 (issue 25): jobs keyed by their inputs (assets and the results-semantics version),
// results sealed to them.
constexpr int kSchemaVersion = 2;

struct StoredInputs {
  std::string kind, spec_sha, payload_sha, assets;
  std::int64_t num_tasks = 0, semantics = 0;
};

// What differs between the stored and the new inputs of a job, in words.
std::string InputsChange(const StoredInputs& was, const StoredInputs& now) {
  std::vector<std::string> what;
  if (was.semantics != now.semantics) {
    what.push_back("the build's results-semantics version changed from " + std::to_string(was.semantics) + " to " +
                   std::to_string(now.semantics));
  }
  if (was.kind != now.kind) what.push_back("its kind changed from '" + was.kind + "' to '" + now.kind + "'");
  if (was.spec_sha != now.spec_sha) what.push_back("its spec (the run's config section) changed");
  if (was.num_tasks != now.num_tasks || was.payload_sha != now.payload_sha) what.push_back("its tasks changed");
  if (const std::string assets = jobs::AssetChanges(was.assets, now.assets); !assets.empty()) what.push_back(assets);
  if (what.empty()) return "its inputs key changed";
  std::string out;
  for (std::size_t i = 0; i < what.size(); ++i) out += (i ? ", " : "") + what[i];
  return out;
}

}  // namespace

std::string ResultSeal(const std::string& inputs_key, std::uint32_t task_id, const std::string& result_sha256) {
  return io::Sha256Hex("gtos-result-seal\n" + inputs_key + "\n" + std::to_string(task_id) + "\n" + result_sha256);
}

void JobStore::CheckPath(const std::filesystem::path& db_path) {
  namespace fs = std::filesystem;
  const std::string fix =
      " (the job store must be a regular SQLite file the coordinator wrote; remove it or use a new --run-dir)";
  std::error_code ec;
  for (const char* side : {"-wal", "-shm", "-journal"}) {  // SQLite's own files beside it
    const fs::path f = db_path.string() + side;
    const fs::file_status st = fs::symlink_status(f, ec);
    if (!ec && fs::exists(st) && !fs::is_regular_file(st)) {
      throw Error(f.string() + ": the job store's " + (side + 1) + " file is not a regular file" + fix);
    }
  }
  const fs::file_status st = fs::symlink_status(db_path, ec);
  if (ec || !fs::exists(st)) return;  // the run creates it
  if (fs::is_symlink(st)) {
    std::error_code ec2;
    (void)fs::status(db_path, ec2);
    throw Error(db_path.string() + ": the job store is a symbolic link" +
                (ec2 ? " that does not resolve (" + ec2.message() + ")" : std::string()) + fix);
  }
  if (fs::is_directory(st)) throw Error(db_path.string() + ": the job store is a directory, not a file" + fix);
  if (!fs::is_regular_file(st)) throw Error(db_path.string() + ": the job store is not a regular file" + fix);
  const std::uintmax_t size = fs::file_size(db_path, ec);
  if (ec || size == 0) return;  // an empty file: SQLite makes it a database
  std::string head(16, '\0');
  if (std::FILE* f = std::fopen(db_path.c_str(), "rb")) {
    head.resize(std::fread(head.data(), 1, head.size(), f));
    std::fclose(f);
  }
  if (head != std::string("SQLite format 3\0", 16)) {
    throw Error(db_path.string() + ": the job store is not an SQLite database" + fix);
  }
}

JobStore::JobStore(const std::filesystem::path& db_path) : path_(db_path) {
  CheckPath(db_path);
  if (sqlite3_open_v2(db_path.c_str(), &db_,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX | SQLITE_OPEN_NOFOLLOW,
                      nullptr) != SQLITE_OK) {
    const std::string msg = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(db_path.string() + ": cannot open the job store: " + msg);
  }
  sqlite3_busy_timeout(db_, 10000);
  // The schema of an existing store is read before anything is written to it.
  bool has_meta = false;
  {
    Stmt t(db_, "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'meta'", path_.string());
    has_meta = t.Step() && t.ColInt(0) == 1;
  }
  if (has_meta) {
    Stmt ver(db_, "SELECT value FROM meta WHERE key = 'schema_version'", path_.string());
    if (ver.Step() && ver.ColText(0) != std::to_string(kSchemaVersion)) {
      throw Error(path_.string() + ": job store schema version " + ver.ColText(0) + ", this build reads " +
                  std::to_string(kSchemaVersion) + " (use a new --run-dir)");
    }
  }
  Exec("PRAGMA journal_mode=WAL");
  Exec("PRAGMA synchronous=FULL");
  Exec("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)");
  Exec("INSERT OR IGNORE INTO meta VALUES ('schema_version', '" + std::to_string(kSchemaVersion) + "')");
  Exec("CREATE TABLE IF NOT EXISTS jobs (job_id TEXT PRIMARY KEY, kind TEXT NOT NULL, spec_sha256 TEXT NOT NULL, "
       "num_tasks INTEGER NOT NULL, payloads_sha256 TEXT NOT NULL, assets TEXT NOT NULL, semantics INTEGER NOT NULL, "
       "inputs_sha256 TEXT NOT NULL, state TEXT NOT NULL)");
  Exec("CREATE TABLE IF NOT EXISTS tasks (job_id TEXT NOT NULL, task_id INTEGER NOT NULL, payload BLOB NOT NULL, "
       "attempts INTEGER NOT NULL DEFAULT 0, failures INTEGER NOT NULL DEFAULT 0, last_error TEXT, "
       "PRIMARY KEY (job_id, task_id))");
  Exec("CREATE TABLE IF NOT EXISTS results (job_id TEXT NOT NULL, task_id INTEGER NOT NULL, "
       "inputs_sha256 TEXT NOT NULL, result BLOB NOT NULL, sha256 TEXT NOT NULL, seal TEXT NOT NULL, "
       "worker TEXT NOT NULL, attempt INTEGER NOT NULL, stored_at REAL NOT NULL, PRIMARY KEY (job_id, task_id))");
}

JobStore::~JobStore() { sqlite3_close(db_); }

void JobStore::Exec(const std::string& sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err != nullptr ? err : "unknown error";
    sqlite3_free(err);
    if (sqlite3_errcode(db_) == SQLITE_FULL) {
      throw Error(path_.string() + ": no space left on device (SQLite: " + msg + "; free space on that file system)");
    }
    throw Error(path_.string() + ": SQLite: " + msg + " [" + sql.substr(0, 60) + "]");
  }
}

OpenedJob JobStore::OpenJob(const jobs::JobSpec& job, const std::vector<std::string>& payloads) {
  std::string all;
  for (const std::string& p : payloads) all += io::Sha256Hex(p);
  StoredInputs now;
  now.kind = job.kind;
  now.spec_sha = io::Sha256Hex(job.spec);
  now.payload_sha = io::Sha256Hex(all);
  now.assets = jobs::AssetListText(job);
  now.num_tasks = static_cast<std::int64_t>(payloads.size());
  now.semantics = jobs::kResultsSemanticsVersion;
  const std::string key =
      io::Sha256Hex("gtos-job-inputs\nsemantics " + std::to_string(now.semantics) + "\nkind " + now.kind + "\nspec " +
                    now.spec_sha + "\ntasks " + std::to_string(now.num_tasks) + " " + now.payload_sha + "\nassets\n" +
                    now.assets);
  OpenedJob out;
  {
    Stmt q(db_, "SELECT kind, spec_sha256, num_tasks, payloads_sha256, semantics, assets, inputs_sha256 FROM jobs "
                "WHERE job_id = ?", path_.string());
    q.Text(1, job.job_id);
    if (q.Step()) {
      out.existed = true;
      if (q.ColText(6) == key) {
        inputs_[job.job_id] = key;
        return out;
      }
      StoredInputs was;
      was.kind = q.ColText(0);
      was.spec_sha = q.ColText(1);
      was.num_tasks = q.ColInt(2);
      was.payload_sha = q.ColText(3);
      was.semantics = q.ColInt(4);
      was.assets = q.ColText(5);
      out.recomputed = true;
      out.changed = InputsChange(was, now);
    }
  }
  Exec("BEGIN IMMEDIATE");
  try {
    if (out.recomputed) {
      Stmt c(db_, "SELECT COUNT(*) FROM results WHERE job_id = ?", path_.string());
      c.Text(1, job.job_id);
      c.Step();
      out.discarded = c.ColInt(0);
      for (const char* table : {"results", "tasks", "jobs"}) {
        Stmt d(db_, std::string("DELETE FROM ") + table + " WHERE job_id = ?", path_.string());
        d.Text(1, job.job_id);
        d.Step();
      }
    }
    Stmt ins(db_, "INSERT INTO jobs VALUES (?, ?, ?, ?, ?, ?, ?, ?, 'running')", path_.string());
    ins.Text(1, job.job_id).Text(2, now.kind).Text(3, now.spec_sha).Int(4, now.num_tasks).Text(5, now.payload_sha);
    ins.Text(6, now.assets).Int(7, now.semantics).Text(8, key);
    ins.Step();
    for (std::size_t i = 0; i < payloads.size(); ++i) {
      Stmt row(db_, "INSERT INTO tasks (job_id, task_id, payload) VALUES (?, ?, ?)", path_.string());
      row.Text(1, job.job_id).Int(2, static_cast<std::int64_t>(i)).Blob(3, payloads[i]);
      row.Step();
    }
    Exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
  inputs_[job.job_id] = key;
  return out;
}

std::string JobStore::InputsKey(const std::string& job_id) const {
  const auto it = inputs_.find(job_id);
  if (it == inputs_.end()) throw Error(path_.string() + ": job " + job_id + " was not opened (a bug)");
  return it->second;
}

std::map<std::uint32_t, std::string> JobStore::Results(const std::string& job_id, std::uint32_t num_tasks) const {
  const std::string key = InputsKey(job_id);
  const std::string fix = " (the store is damaged or was edited; use a new --run-dir)";
  std::map<std::uint32_t, std::string> out;
  Stmt q(db_, "SELECT task_id, result, sha256, seal, inputs_sha256 FROM results WHERE job_id = ?", path_.string());
  q.Text(1, job_id);
  while (q.Step()) {
    const std::int64_t t = q.ColInt(0);
    if (t < 0 || t >= static_cast<std::int64_t>(num_tasks)) {
      throw Error(path_.string() + ": stored result of " + job_id + " has task id " + std::to_string(t) +
                  ", outside the job's " + std::to_string(num_tasks) + " tasks (the store is damaged; use a new --run-dir)");
    }
    const std::string where = path_.string() + ": stored result of " + job_id + " task " + std::to_string(t);
    std::string r = q.ColBlob(1);
    const std::string sha = io::Sha256Hex(r);
    if (sha != q.ColText(2)) throw Error(where + " does not match its SHA-256" + fix);
    if (q.ColText(4) != key) throw Error(where + " was stored under other inputs than its job's" + fix);
    if (q.ColText(3) != ResultSeal(key, static_cast<std::uint32_t>(t), sha)) {
      throw Error(where + " does not match its seal (changed, or moved from another task or job, after it was stored)" +
                  fix);
    }
    out[static_cast<std::uint32_t>(t)] = std::move(r);
  }
  return out;
}

std::map<std::uint32_t, std::uint32_t> JobStore::Attempts(const std::string& job_id) const {
  std::map<std::uint32_t, std::uint32_t> out;
  Stmt q(db_, "SELECT task_id, attempts FROM tasks WHERE job_id = ? AND attempts > 0", path_.string());
  q.Text(1, job_id);
  while (q.Step()) {
    const std::int64_t t = q.ColInt(0), a = q.ColInt(1);
    if (t >= 0 && t <= INT32_MAX && a > 0 && a <= INT32_MAX) {
      out[static_cast<std::uint32_t>(t)] = static_cast<std::uint32_t>(a);
    }
  }
  return out;
}

bool JobStore::StoreResult(const std::string& job_id, std::uint32_t task_id, const std::string& result,
                           const std::string& sha256, const std::string& worker, std::uint32_t attempt) {
  const std::string key = InputsKey(job_id);
  Stmt q(db_, "INSERT OR IGNORE INTO results VALUES (?, ?, ?, ?, ?, ?, ?, ?, julianday('now'))", path_.string());
  q.Text(1, job_id).Int(2, task_id).Text(3, key).Blob(4, result).Text(5, sha256).Text(6, ResultSeal(key, task_id, sha256));
  q.Text(7, worker).Int(8, attempt);
  q.Step();
  return sqlite3_changes(db_) == 1;
}

void JobStore::RecordAttempt(const std::string& job_id, std::uint32_t task_id) {
  Stmt q(db_, "UPDATE tasks SET attempts = attempts + 1 WHERE job_id = ? AND task_id = ?", path_.string());
  q.Text(1, job_id).Int(2, task_id);
  q.Step();
}

void JobStore::RecordFailure(const std::string& job_id, std::uint32_t task_id, const std::string& reason) {
  Stmt q(db_, "UPDATE tasks SET failures = failures + 1, last_error = ? WHERE job_id = ? AND task_id = ?",
         path_.string());
  q.Text(1, reason).Text(2, job_id).Int(3, task_id);
  q.Step();
}

void JobStore::SetJobState(const std::string& job_id, const std::string& state) {
  Stmt q(db_, "UPDATE jobs SET state = ? WHERE job_id = ?", path_.string());
  q.Text(1, state).Text(2, job_id);
  q.Step();
}

std::optional<std::string> JobStore::JobState(const std::string& job_id) const {
  Stmt q(db_, "SELECT state FROM jobs WHERE job_id = ?", path_.string());
  q.Text(1, job_id);
  if (!q.Step()) return std::nullopt;
  return q.ColText(0);
}

std::int64_t JobStore::CountResults(const std::string& job_id) const {
  Stmt q(db_, "SELECT COUNT(DISTINCT task_id) FROM results WHERE job_id = ?", path_.string());
  q.Text(1, job_id);
  q.Step();
  return q.ColInt(0);
}

std::int64_t JobStore::CountResultRows(const std::string& job_id) const {
  Stmt q(db_, "SELECT COUNT(*) FROM results WHERE job_id = ?", path_.string());
  q.Text(1, job_id);
  q.Step();
  return q.ColInt(0);
}

}  // namespace gtos::coord
