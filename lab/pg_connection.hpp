#pragma once
// PgConnection: one libpq connection to the lab database whose every wait is bounded.
//
// Why bounded: standd sends from a thread of its own, but a call that never returns would
// still stop delivery for good, hold up standd's exit, and standcal history must fail rather
// than hang. So libpq is driven through its non-blocking API and poll(): the connect waits at
// most `connect_timeout_s`, a statement at most `statement_timeout_ms` (also the session's
// statement_timeout, so the server cancels it itself) plus a grace for the reply, and a
// readable `stop_fd` (an eventfd the owner signals) ends any wait at once with an error.
// TCP keepalives notice a server that vanished under an idle connection.
//
// The DSN is a libpq connection URI or keyword string (check_dsn() parses it with libpq's own
// parser and refuses a password in it); the password comes from `password` (standd's
// lab.password_file) or libpq's PGPASSFILE / ~/.pgpass. Errors come back as Result, with
// libpq's message on one line; nothing here throws.

#include <libpq-fe.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace calstand::lab {

struct PgOptions {
  std::string dsn;
  std::string password;  // "" = libpq's password file
  int connect_timeout_s = 5;
  int statement_timeout_ms = 10000;
  std::string application_name = "standd";
  int stop_fd = -1;  // readable = give up every wait now; -1 = none
};

// Parses `dsn` as libpq would; an error when it does not parse or holds a password.
Result<void> check_dsn(const std::string& dsn);

// The result of one statement; frees itself.
using PgResult = std::unique_ptr<PGresult, decltype(&PQclear)>;

class PgConnection {
 public:
  static Result<PgConnection> connect(const PgOptions& options);
  PgConnection(PgConnection&&) noexcept = default;
  PgConnection& operator=(PgConnection&&) noexcept = default;

  // A statement with text parameters ($1, $2, …; an empty optional is NULL). Success for a
  // command or a query; the rows are in the result.
  Result<PgResult> exec(const std::string& sql, const std::vector<const char*>& params = {});
  bool ok() const;  // the connection is still usable (false after the server went away)

 private:
  PgConnection(PGconn* c, const PgOptions& o)
      : conn_(c, &PQfinish), stop_fd_(o.stop_fd), statement_timeout_ms_(o.statement_timeout_ms) {}
  // Waits until the socket is ready for `events` or the deadline passes or stop_fd fires.
  Result<void> wait_socket(short events, int64_t deadline_ns);
  std::unique_ptr<PGconn, decltype(&PQfinish)> conn_;
  int stop_fd_ = -1;
  int statement_timeout_ms_ = 10000;
};

// libpq's message on one line (it ends its messages with newlines and may add DETAIL lines).
std::string one_line(const char* message);

}  // namespace calstand::lab
