#pragma once
// standctl's command line (docs/api.md): `standctl [--api ADDR] [--token-file F] [--json] CMD …`
// with CMD one of status, calibrate, sessions, show, abort, resume, result, confirm, ports,
// reset, plans; an unknown CMD is named ("standctl: unknown command 'foo'", exit 2).
// ADDR defaults to $STANDD_API, else unix:/run/standd/api.sock; the token to the file
// --token-file, else $STANDD_TOKEN_FILE, else /etc/standd/token when ADDR is tcp and that
// file is readable. Output goes to `out` (tables, or JSON with --json), messages to `err`.
// Exit codes: 0 ok, 1 error reply or connection failure (the message printed), 2 usage.

#include <ostream>

namespace calstand::standctl {

// `tty`: stdout is a terminal, so calibrate --wait redraws one progress line in place.
int standctl_main(int argc, char** argv, std::ostream& out, std::ostream& err, bool tty);

}  // namespace calstand::standctl
