#!/usr/bin/env python3
"""python-can, an independent implementation of the candump -L and Vector ASC formats, against
rigd's (tests/record_import.rs):

  can_logs.py read LOG          prints "<n> frames": python-can read rigd's candump export whole
  can_logs.py convert IN OUT    IN (candump -L) read by python-can, written by python-can's writer
                                for OUT's extension (.log: CanutilsLogWriter, .asc: ASCWriter)

Exit 2 when python-can is missing (pip install python-can), 1 on any other failure.
"""

import sys

try:
    import can
except ImportError as e:  # pragma: no cover
    print(f"python-can is missing ({e}): pip install python-can", file=sys.stderr)
    sys.exit(2)


def read(path):
    n = 0
    for msg in can.CanutilsLogReader(path):
        if msg.is_fd or msg.is_remote_frame:
            raise SystemExit(f"{path}: python-can read an FD or remote frame: {msg}")
        n += 1
    print(f"{n} frames")


def convert(src, dst):
    writer = can.ASCWriter(dst) if dst.endswith(".asc") else can.CanutilsLogWriter(dst)
    try:
        for msg in can.CanutilsLogReader(src):
            writer.on_message_received(msg)
    finally:
        writer.stop()


def main(argv):
    if len(argv) == 3 and argv[1] == "read":
        read(argv[2])
    elif len(argv) == 4 and argv[1] == "convert":
        convert(argv[2], argv[3])
    else:
        print(__doc__, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
