#!/usr/bin/python3
"""A Modbus TCP table for the probe test, written from docs/configuration.md only (not the project's map).

usage: pymodbus_table.py PORT

Unit 5. Registers (zero-based addresses):
  outer: encoder input 2000-2001 int32, low word first, 1e-4 deg/count: 123.4567 deg
         status holding 1020: in_position bit 3, fault bit 9, interlock_ok bit 12 -> 0x1008
  inner: encoder holding 3100-3101 float32, high word first: -45.25 deg (0xC235 0x0000)
         status input 3300: in_position bit 0, fault bit 1 -> 0x0002 (fault, not in position)
"""
import logging
import struct
import sys

from pymodbus.datastore import ModbusSequentialDataBlock, ModbusServerContext, ModbusSlaveContext
from pymodbus.server import StartTcpServer


def main():
    port = int(sys.argv[1])
    hr = [0] * 4000
    ir = [0] * 4000
    counts = round(123.4567 / 1e-4)                  # 1234567
    ir[2000], ir[2001] = counts & 0xFFFF, counts >> 16  # low word first
    hr[1020] = (1 << 3) | (1 << 12)
    hi, lo = struct.unpack(">HH", struct.pack(">f", -45.25))
    hr[3100], hr[3101] = hi, lo
    ir[3300] = 1 << 1
    store = ModbusSlaveContext(hr=ModbusSequentialDataBlock(0, hr),
                               ir=ModbusSequentialDataBlock(0, ir), zero_mode=True)
    logging.basicConfig(level=logging.ERROR)
    StartTcpServer(context=ModbusServerContext(slaves={5: store}, single=False),
                   address=("127.0.0.1", port))


if __name__ == "__main__":
    main()
