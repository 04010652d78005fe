#include "lab/pg_connection.hpp"

#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <string_view>

namespace calstand::lab {

namespace {

int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

// What the server may take beyond statement_timeout to say that it cancelled the statement.
constexpr int64_t kReplyGraceNs = 5'000'000'000;

}  // namespace

std::string one_line(const char* message) {
  std::string out;
  for (const char* p = message ? message : ""; *p; ++p) {
    const char c = *p;
    if (c == '\n' || c == '\r' || c == '\t') {
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else {
      out += c;
    }
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out.empty() ? "unknown error" : out;
}

Result<void> check_dsn(const std::string& dsn) {
  char* err = nullptr;
  PQconninfoOption* opts = PQconninfoParse(dsn.c_str(), &err);
  if (!opts) {
    Error e{one_line(err ? err : "out of memory")};
    PQfreemem(err);
    return e;
  }
  bool has_password = false;
  for (PQconninfoOption* o = opts; o->keyword; ++o)
    if (std::string_view(o->keyword) == "password" && o->val && *o->val) has_password = true;
  PQconninfoFree(opts);
  if (has_password)
    return Error{
        "holds a password: give it in a password file (PGPASSFILE, ~/.pgpass or standd's "
        "lab.password_file), never in the URI"};
  return success();
}

Result<void> PgConnection::wait_socket(short events, int64_t deadline_ns) {
  for (;;) {
    const int64_t left_ns = deadline_ns - now_ns();
    if (left_ns <= 0) return Error{"timed out"};
    pollfd fds[2] = {{PQsocket(conn_.get()), events, 0}, {stop_fd_, POLLIN, 0}};
    const int n = ::poll(fds, stop_fd_ >= 0 ? 2 : 1,
                         static_cast<int>(std::min<int64_t>(left_ns / 1'000'000 + 1, 60'000)));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return Error{std::string("poll: ") + std::strerror(errno)};
    if (stop_fd_ >= 0 && (fds[1].revents & POLLIN)) return Error{"stopped"};
    if (fds[0].revents != 0) return success();
  }
}

Result<PgConnection> PgConnection::connect(const PgOptions& o) {
  // The server cancels a statement that runs longer; lock_timeout likewise for a lock that
  // another writer holds (two stands migrating the schema at once).
  const std::string server_options =
      "-c statement_timeout=" + std::to_string(o.statement_timeout_ms) +
      " -c lock_timeout=" + std::to_string(o.statement_timeout_ms);
  const std::string timeout = std::to_string(o.connect_timeout_s);
  // The DSN first and expanded (expand_dbname), then ours: later keywords win, so the bounds
  // hold whatever the DSN says.
  std::vector<const char*> keys = {
      "dbname",          "connect_timeout",     "options",         "application_name", "keepalives",
      "keepalives_idle", "keepalives_interval", "keepalives_count"};
  std::vector<const char*> values = {o.dsn.c_str(),
                                     timeout.c_str(),
                                     server_options.c_str(),
                                     o.application_name.c_str(),
                                     "1",
                                     "10",
                                     "5",
                                     "3"};
  if (!o.password.empty()) {
    keys.push_back("password");
    values.push_back(o.password.c_str());
  }
  keys.push_back(nullptr);
  values.push_back(nullptr);
  PGconn* c = PQconnectStartParams(keys.data(), values.data(), /*expand_dbname=*/1);
  if (!c) return Error{"out of memory"};
  PgConnection conn(c, o);
  if (PQstatus(c) == CONNECTION_BAD) return Error{one_line(PQerrorMessage(c))};
  // PQconnectPoll leaves connect_timeout to its caller: this deadline is for the whole connect,
  // every address of the DSN included.
  const int64_t deadline_ns = now_ns() + int64_t{o.connect_timeout_s} * 1'000'000'000;
  for (;;) {
    const PostgresPollingStatusType st = PQconnectPoll(c);
    if (st == PGRES_POLLING_OK) break;
    if (st == PGRES_POLLING_FAILED) return Error{one_line(PQerrorMessage(c))};
    const short events = st == PGRES_POLLING_READING ? POLLIN : POLLOUT;
    if (auto ok = conn.wait_socket(events, deadline_ns); !ok)
      return Error{"connect: " + ok.error().message +
                   (ok.error().message == "timed out"
                        ? " after " + std::to_string(o.connect_timeout_s) + " s"
                        : "")};
  }
  if (PQsetnonblocking(c, 1) != 0) return Error{one_line(PQerrorMessage(c))};
  return conn;
}

Result<PgResult> PgConnection::exec(const std::string& sql,
                                    const std::vector<const char*>& params) {
  PGconn* c = conn_.get();
  const int64_t deadline_ns = now_ns() + int64_t{statement_timeout_ms_} * 1'000'000 + kReplyGraceNs;
  if (!c) return Error{"no connection"};
  // Without parameters the simple protocol, which takes several statements in one text (the
  // schema); with them the extended one, which takes one.
  const int sent = params.empty()
                       ? PQsendQuery(c, sql.c_str())
                       : PQsendQueryParams(c, sql.c_str(), static_cast<int>(params.size()), nullptr,
                                           params.data(), nullptr, nullptr, 0);
  if (!sent) return Error{one_line(PQerrorMessage(c))};
  for (;;) {  // send what libpq buffered
    const int f = PQflush(c);
    if (f == 0) break;
    if (f < 0) return Error{one_line(PQerrorMessage(c))};
    if (auto ok = wait_socket(POLLIN | POLLOUT, deadline_ns); !ok) {
      conn_.reset();
      return Error{"statement: " + ok.error().message};
    }
    if (!PQconsumeInput(c)) return Error{one_line(PQerrorMessage(c))};
  }
  PgResult last(nullptr, &PQclear);
  for (;;) {
    while (PQisBusy(c)) {
      if (auto ok = wait_socket(POLLIN, deadline_ns); !ok) {
        // The connection is in an unknown state now: nobody may use it again.
        conn_.reset();
        return Error{"statement: " + ok.error().message};
      }
      if (!PQconsumeInput(c)) return Error{one_line(PQerrorMessage(c))};
    }
    PGresult* r = PQgetResult(c);
    if (!r) break;
    // The first error of a multi-statement text is the one to report; later results are
    // usually not there after it.
    if (!last || PQresultStatus(last.get()) == PGRES_COMMAND_OK ||
        PQresultStatus(last.get()) == PGRES_TUPLES_OK)
      last.reset(r);
    else
      PQclear(r);
  }
  if (!last) return Error{one_line(PQerrorMessage(c))};
  const ExecStatusType st = PQresultStatus(last.get());
  if (st != PGRES_COMMAND_OK && st != PGRES_TUPLES_OK)
    return Error{one_line(PQresultErrorMessage(last.get()))};
  return last;
}

bool PgConnection::ok() const { return conn_ && PQstatus(conn_.get()) == CONNECTION_OK; }

}  // namespace calstand::lab
