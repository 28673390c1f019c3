"""cantools side of the rigd/cantools agreement test (tests/cantools_agreement.rs).

Reads one JSON request on stdin:
  {"dbc": path,
   "encode": [{"message": name, "values": {signal: physical}}],
   "decode": [{"id": int, "data": hex}],
   "checksums": [{"id": int, "data": hex, "byte": index}]}
and writes {"encoded": [hex], "decoded": [{signal: f64 bits}], "checksums": [int],
"cycle_times": {message: {"cycle_time_ms": int or null, "send_type": str or null}}}, physical
values as the integer bit patterns of their IEEE-754 doubles, cycle times and send types as
cantools reads the GenMsgCycleTime and GenMsgSendType attributes.
Checksums use crccheck's CRC-8 SAE J1850, independently of rigd's implementation.
"""
import json
import struct
import sys

import cantools
from crccheck.crc import Crc8SaeJ1850


def main():
    req = json.load(sys.stdin)
    db = cantools.database.load_file(req["dbc"])
    encoded = [
        db.encode_message(c["message"], c["values"], strict=True).hex()
        for c in req["encode"]
    ]
    decoded = []
    for c in req["decode"]:
        values = db.decode_message(c["id"], bytes.fromhex(c["data"]), decode_choices=False)
        # As IEEE-754 bit patterns: JSON float parsers need not round-trip the last bit.
        decoded.append({k: struct.unpack("<Q", struct.pack("<d", float(v)))[0] for k, v in values.items()})
    checksums = []
    for c in req["checksums"]:
        data = bytes.fromhex(c["data"])
        payload = bytes(b for i, b in enumerate(data) if i != c["byte"])
        checksums.append(Crc8SaeJ1850.calc(c["id"].to_bytes(2, "little") + payload))
    cycle_times = {
        m.name: {"cycle_time_ms": m.cycle_time, "send_type": m.send_type} for m in db.messages
    }
    json.dump(
        {"encoded": encoded, "decoded": decoded, "checksums": checksums, "cycle_times": cycle_times},
        sys.stdout,
    )


if __name__ == "__main__":
    main()
