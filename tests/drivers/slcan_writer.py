#!/usr/bin/python3
"""Writes IMU frames with python-can's slcan interface into a serial device (a pty).

usage: slcan_writer.py DEVICE COUNT PERIOD_S [loop]

Sample k carries, in raw units, acc = (1000+k, -2000-k, 9810) as Intel int16 in standard
frame 0x100, and gyro = (k-50, 7, -3) as Motorola int16 plus counter k % 256 in extended frame
0x18FF0101 — the layout of tests/drivers/test_slcan_imu.cpp (and the probe test's config).
With "loop" it repeats the COUNT samples until killed.
"""
import struct
import sys
import time

import can


def frames(k):
    acc = struct.pack("<hhh", 1000 + k, -2000 - k, 9810)
    gyro = struct.pack(">hhhB", k - 50, 7, -3, k % 256)
    return (can.Message(arbitration_id=0x100, is_extended_id=False, data=acc),
            can.Message(arbitration_id=0x18FF0101, is_extended_id=True, data=gyro))


def main():
    device, count, period = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    loop = len(sys.argv) > 4 and sys.argv[4] == "loop"
    bus = can.Bus(interface="slcan", channel=device, bitrate=500000, sleep_after_open=0)
    try:
        while True:
            for k in range(count):
                for m in frames(k):
                    bus.send(m)
                if period > 0:
                    time.sleep(period)
            if not loop:
                break
        time.sleep(0.2)  # let the pty drain before the port closes
    finally:
        bus.shutdown()


if __name__ == "__main__":
    main()
