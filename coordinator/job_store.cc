#include "coordinator/job_store.h"

#include <sqlite3.h>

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
    throw Error(where_ + ": SQLite " + what + " failed: " + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
  std::string where_;
};

constexpr int kSchemaVersion = 1;

}  // namespace

JobStore::JobStore(const std::filesystem::path& db_path) : path_(db_path) {
  if (sqlite3_open_v2(db_path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string msg = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error(db_path.string() + ": cannot open the job store: " + msg);
  }
  sqlite3_busy_timeout(db_, 10000);
  Exec("PRAGMA journal_mode=WAL");
  Exec("PRAGMA synchronous=FULL");
  Exec("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)");
  Exec("CREATE TABLE IF NOT EXISTS jobs (job_id TEXT PRIMARY KEY, kind TEXT NOT NULL, spec_sha256 TEXT NOT NULL, "
       "num_tasks INTEGER NOT NULL, payloads_sha256 TEXT NOT NULL, state TEXT NOT NULL)");
  Exec("CREATE TABLE IF NOT EXISTS tasks (job_id TEXT NOT NULL, task_id INTEGER NOT NULL, payload BLOB NOT NULL, "
       "attempts INTEGER NOT NULL DEFAULT 0, failures INTEGER NOT NULL DEFAULT 0, last_error TEXT, "
       "PRIMARY KEY (job_id, task_id))");
  Exec("CREATE TABLE IF NOT EXISTS results (job_id TEXT NOT NULL, task_id INTEGER NOT NULL, result BLOB NOT NULL, "
       "sha256 TEXT NOT NULL, worker TEXT NOT NULL, attempt INTEGER NOT NULL, stored_at REAL NOT NULL, "
       "PRIMARY KEY (job_id, task_id))");
  Stmt ver(db_, "SELECT value FROM meta WHERE key = 'schema_version'", path_.string());
  if (ver.Step()) {
    if (ver.ColText(0) != std::to_string(kSchemaVersion)) {
      throw Error(path_.string() + ": job store schema version " + ver.ColText(0) + ", this build reads " +
                  std::to_string(kSchemaVersion) + " (use a new --run-dir)");
    }
  } else {
    Exec("INSERT INTO meta VALUES ('schema_version', '" + std::to_string(kSchemaVersion) + "')");
  }
}

JobStore::~JobStore() { sqlite3_close(db_); }

void JobStore::Exec(const std::string& sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err != nullptr ? err : "unknown error";
    sqlite3_free(err);
    throw Error(path_.string() + ": SQLite: " + msg + " [" + sql.substr(0, 60) + "]");
  }
}

void JobStore::OpenJob(const std::string& job_id, const std::string& kind, const std::string& spec,
                       const std::vector<std::string>& payloads) {
  std::string all;
  for (const std::string& p : payloads) all += io::Sha256Hex(p);
  const std::string spec_sha = io::Sha256Hex(spec), payload_sha = io::Sha256Hex(all);
  Stmt q(db_, "SELECT kind, spec_sha256, num_tasks, payloads_sha256 FROM jobs WHERE job_id = ?", path_.string());
  q.Text(1, job_id);
  if (q.Step()) {
    if (q.ColText(0) != kind || q.ColText(1) != spec_sha || q.ColInt(2) != static_cast<std::int64_t>(payloads.size()) ||
        q.ColText(3) != payload_sha) {
      throw Error(path_.string() + ": job " + job_id + " is stored with another kind, spec or tasks (a run directory "
                  "belongs to one config and one build; use a new --run-dir)");
    }
    return;
  }
  Exec("BEGIN IMMEDIATE");
  try {
    Stmt ins(db_, "INSERT INTO jobs VALUES (?, ?, ?, ?, ?, 'running')", path_.string());
    ins.Text(1, job_id).Text(2, kind).Text(3, spec_sha).Int(4, static_cast<std::int64_t>(payloads.size())).Text(5, payload_sha);
    ins.Step();
    for (std::size_t i = 0; i < payloads.size(); ++i) {
      Stmt row(db_, "INSERT INTO tasks (job_id, task_id, payload) VALUES (?, ?, ?)", path_.string());
      row.Text(1, job_id).Int(2, static_cast<std::int64_t>(i)).Blob(3, payloads[i]);
      row.Step();
    }
    Exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::map<std::uint32_t, std::string> JobStore::Results(const std::string& job_id, std::uint32_t num_tasks) const {
  std::map<std::uint32_t, std::string> out;
  Stmt q(db_, "SELECT task_id, result, sha256 FROM results WHERE job_id = ?", path_.string());
  q.Text(1, job_id);
  while (q.Step()) {
    const std::int64_t t = q.ColInt(0);
    if (t < 0 || t >= static_cast<std::int64_t>(num_tasks)) {
      throw Error(path_.string() + ": stored result of " + job_id + " has task id " + std::to_string(t) +
                  ", outside the job's " + std::to_string(num_tasks) + " tasks (the store is damaged; use a new --run-dir)");
    }
    std::string r = q.ColBlob(1);
    if (io::Sha256Hex(r) != q.ColText(2)) {
      throw Error(path_.string() + ": stored result of " + job_id + " task " + std::to_string(q.ColInt(0)) +
                  " does not match its SHA-256 (the store is damaged; use a new --run-dir)");
    }
    out[static_cast<std::uint32_t>(q.ColInt(0))] = std::move(r);
  }
  return out;
}

bool JobStore::StoreResult(const std::string& job_id, std::uint32_t task_id, const std::string& result,
                           const std::string& sha256, const std::string& worker, std::uint32_t attempt) {
  Stmt q(db_, "INSERT OR IGNORE INTO results VALUES (?, ?, ?, ?, ?, ?, julianday('now'))", path_.string());
  q.Text(1, job_id).Int(2, task_id).Blob(3, result).Text(4, sha256).Text(5, worker).Int(6, attempt);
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
