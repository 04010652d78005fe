#pragma once
// A subset of the Vector DBC format: enough to take an IMU's CAN signal layout from the
// vendor's .dbc file instead of retyping it into [[imu.signal]].
//
// Understood: `BO_ <id> <name>: <dlc> <sender>` (id bit 31 set = extended 29-bit id) and
// `SG_ <name> [M|mN] : <start>|<length>@<1|0><+|-> (<factor>,<offset>) [<min>|<max>] "<unit>"
// <receivers>`. @1 is Intel (little), @0 Motorola (big) with DBC's start-bit convention, the
// same as CanSignalSpec's. Every other line (VERSION, NS_, BU_, CM_, BA_, VAL_, …) is skipped.
// Multiplexing is not supported: a multiplexor (M) is kept as a plain signal, multiplexed
// signals (mN) are kept but flagged, never mapped to a quantity, and noted.
//
// Errors are calstand::LocatedError "FILE:LINE: key: what". Pure: parses text; reading the
// file is the caller's business.

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "protocol/can_signal_spec.hpp"
#include "protocol/quantity.hpp"

namespace calstand::protocol {

struct DbcSignal {
  std::string name;
  int line = 0;
  int start_bit = 0;
  int length = 0;
  ByteOrder byte_order = ByteOrder::little;
  bool is_signed = false;
  double factor = 1.0;
  double offset = 0.0;
  std::string unit;
  bool multiplexed = false;  // an mN signal: present only in some frames
};

struct DbcMessage {
  uint32_t id = 0;
  bool extended = false;
  std::string name;
  int dlc = 8;
  int line = 0;
  std::vector<DbcSignal> signals;
};

struct DbcFile {
  std::vector<DbcMessage> messages;
  std::vector<std::string> notes;  // things skipped that a user may want to know about
};

DbcFile parse_dbc(std::string_view text, const std::string& source_name);

// Maps DBC signal names to quantities. `names` maps a DBC signal name to a quantity; a
// signal not in `names` whose name equals a quantity name (case-insensitively) maps to it.
// Unmapped signals are ignored. It is an error (LocatedError at the signal's line) for two
// signals to map to one quantity, for a mapped signal to be multiplexed or not to fit the
// frame.
std::vector<CanSignalSpec> dbc_signals(const DbcFile& dbc, const std::string& source_name,
                                       const std::map<std::string, Quantity>& names = {});

}  // namespace calstand::protocol
