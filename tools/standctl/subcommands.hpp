#pragma once
// standctl's subcommands, one file each (cmd_*.cpp); standctl_main (commands.cpp) parses the
// command line and calls one. Each returns the exit code, having printed what it had to.

#include <string>

#include "tools/standctl/command_context.hpp"

namespace calstand::standctl {

int cmd_status(Ctx& c);
int cmd_calibrate(Ctx& c);
int cmd_sessions(Ctx& c);
int cmd_show(Ctx& c);
int cmd_action(Ctx& c, const std::string& action);  // abort, resume, confirm
int cmd_reset(Ctx& c);
int cmd_result(Ctx& c);
int cmd_ports(Ctx& c);
int cmd_plans(Ctx& c);  // plans [NAME]
int cmd_watch(Ctx& c);  // follow a session live, as calibrate --wait

}  // namespace calstand::standctl
