#!/usr/bin/env python3
"""Writes the seed corpora of tests/fuzz/corpus/ (run from anywhere; overwrites the seeds it names).

The seeds are the real formats: RSI <Rob> datagrams as the KRC (public captures) and the simulated
KRC send them, TX/BX replies in the layout the simulated tracker (drivers/sim/tracker/src/
ndi_device.cpp) produces, EKI CbState records as write_state() writes them, JSON-RPC requests of
docs/api.md, and the shipped configurations. Inputs the fuzzers found are added beside them by hand
(name them after what they caught)."""
import os
import shutil
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CORPUS = os.path.join(HERE, "corpus")


def crc16(data: bytes, crc: int = 0) -> int:
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ 0xA001 if crc & 1 else crc >> 1
    return crc


def put(target: str, name: str, data):
    if isinstance(data, str):
        data = data.encode()
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


# --- RSI ----------------------------------------------------------------------------------------
REAL = ('<Rob Type="KUKA"><AIPos A1="0.0" A2="-90.0" A3="90.0" A4="0.0" A5="0.0" A6="0.0"/>'
        '<ASPos A1="0.0" A2="-90.0" A3="90.0" A4="0.0" A5="0.0" A6="0.0"/><Delay D="0"/>'
        '<Tech C11="0.0" C12="0.0" C13="0.0" C14="0.0" C15="0.0" C16="0.0"  C17="0.0" C18="0.0" '
        'C19="0.0" C110="0.0"/><DiL>0</DiL><Digout o1="0" o2="0" o3="0"/><Source1>-19.8</Source1>'
        '<IPOC>762192</IPOC></Rob>\n')
CART = ('<Rob Type="KUKA"><RIst X="540.0" Y="0.0" Z="895.0" A="-180.0" B="0.0" C="-180.0"/>'
        '<RSol X="540.0" Y="0.0" Z="895.0" A="180.0" B="0.0" C="180.0"/><Delay D="100"/>'
        '<Tech C11="0.0" C12="0.0" C13="0.0" C14="0.0" C15="0.0" C16="0.0" C17="0.0" C18="0.0" '
        'C19="0.0" C110="0.0"/><DiL>0</DiL><Digout o1="0" o2="0" o3="0"/><Source1>3.5</Source1>'
        '<IPOC>6580928</IPOC></Rob>')
SIM = ('<Rob Type="KUKA"><RIst X="812.3456" Y="-120.0000" Z="1004.5000" A="179.9999" B="-0.0001" '
       'C="-179.5000"/><RSol X="812.3400" Y="-120.0000" Z="1004.5000" A="180.0000" B="0.0000" '
       'C="-179.5000"/><AIPos A1="-8.4012" A2="-85.1200" A3="95.3300" A4="0.0000" A5="-10.2100" '
       'A6="8.4012"/><ASPos A1="-8.4000" A2="-85.1200" A3="95.3300" A4="0.0000" A5="-10.2100" '
       'A6="8.4000"/><EIPos E1="0.0000" E2="0.0000" E3="0.0000" E4="0.0000" E5="0.0000" '
       'E6="0.0000"/><MACur A1="0.0000" A2="0.0000" A3="0.0000" A4="0.0000" A5="0.0000" '
       'A6="0.0000"/><Delay D="2"/><Tech C11="0.0000" C12="0.0000" C13="0.0000" C14="0.0000" '
       'C15="0.0000" C16="0.0000"  C17="0.0000" C18="0.0000" C19="0.0000" C110="0.0000"/>'
       '<DiL>0</DiL><Digout o1="0" o2="0" o3="0"/><IPOC>4294967296</IPOC></Rob>\n')
put("fuzz_rsi_parser", "real_krc4_capture.xml", REAL)
put("fuzz_rsi_parser", "cartesian_capture.xml", CART)
put("fuzz_rsi_parser", "sim_krc_datagram.xml", SIM)
put("fuzz_rsi_parser", "declaration_and_spacing.xml",
    '<?xml version="1.0"?>\r\n<Rob  TYPE = \'KUKA\' >\n  <IPOC> 99 </IPOC>\n'
    '  <ESPos E1="1e3" E2="+2.5" E3="-0" E4="inf" E5="nan" E6=" 7 "/>\n</Rob>\n')
put("fuzz_rsi_parser", "empty_first_frame.xml", '<Rob Type="KUKA"></Rob>')

# --- NDI TX / BX (the simulated tracker's layout) -------------------------------------------------


def hexs(v, n):
    return "%0*X" % (n, v)


def fixed(v, digits, scale):
    n = int(round(v * scale))
    lim = 10 ** digits - 1
    n = max(-lim, min(lim, n))
    return ("-" if n < 0 else "+") + "%0*d" % (digits, abs(n))


TOOLS = [  # handle, valid, q(w,x,y,z), p mm, port status
    (0x01, True, (0.7071, 0.0, 0.7071, 0.0), (812.35, -120.0, -1804.5), 0x31),
    (0x02, True, (1.0, 0.0, 0.0, 0.0), (-250.0, 300.25, -1500.0), 0x31),
    (0x03, False, None, None, 0x71),
]
STRAYS = [((10.0, 20.0, -1600.0), False), ((-900.0, 0.0, -3500.0), True)]
FRAME = 0x0001A2B3


def tx_payload(options, tools=TOOLS, strays=STRAYS, frame=FRAME):
    all_rep = options & 0x0800
    s = hexs(len(tools), 2)
    for h, valid, q, p, ps in tools:
        s += hexs(h, 2)
        if valid:
            s += "".join(fixed(c, 5, 10000.0) for c in q)
            s += "".join(fixed(c, 6, 100.0) for c in p)
            s += fixed(0.12, 5, 10000.0)
        else:
            s += "MISSING"
        s += hexs(ps, 8) + hexs(frame, 8)
        if options & 0x0002:
            s += "0" * 20
        if options & 0x0004:
            s += "MISSING"
        if options & 0x0008:
            s += "04" + "2" + "".join(fixed(c, 6, 100.0) for c in (1.0, 2.0, 3.0)) * (4 if all_rep else 3)
        s += "\n"
    if options & 0x1000:
        s += hexs(len(strays), 2)
        chars = (len(strays) + 3) // 4
        pad = chars * 4 - len(strays)
        for c in range(chars):
            nib = 0
            for b in range(4):
                bit = c * 4 + b
                nib <<= 1
                if bit >= pad and strays[bit - pad][1]:
                    nib |= 1
            s += "%X" % nib
        for p, oov in strays:
            if oov and not all_rep:
                continue
            s += "".join(fixed(c, 6, 100.0) for c in p)
    s += "0000"
    return s


def ndi_reply(payload: str) -> bytes:
    return (payload + hexs(crc16(payload.encode()), 4) + "\r").encode()


def option_byte(options):
    b = 0
    if options & 0x0002: b |= 0x01
    if options & 0x0004: b |= 0x02
    if options & 0x0008: b |= 0x04
    if options & 0x0800: b |= 0x08
    if options & 0x1000: b |= 0x10
    return b


def bx_body(options, tools=TOOLS, strays=STRAYS, frame=FRAME):
    b = struct.pack("<B", len(tools))
    for h, valid, q, p, ps in tools:
        b += struct.pack("<BB", h, 0x01 if valid else 0x02)
        if valid:
            b += struct.pack("<8f", *q, *p, 0.12)
        b += struct.pack("<II", ps, frame)
        if options & 0x0002:
            b += bytes(11)
        if options & 0x0004:
            b += struct.pack("<B", 0x02)
        if options & 0x0008:
            b += struct.pack("<BB", 2, 0x02) + struct.pack("<6f", 1, 2, 3, 4, 5, 6)
    if options & 0x1000:
        b += struct.pack("<B", len(strays))
        for i in range((len(strays) + 7) // 8):
            byte = 0
            for k in range(8):
                if i * 8 + k < len(strays) and strays[i * 8 + k][1]:
                    byte |= 1 << k
            b += struct.pack("<B", byte)
        for p, _ in strays:
            b += struct.pack("<3f", *p)
    b += struct.pack("<H", 0)
    return b


def bx_frame(body: bytes) -> bytes:
    h = b"\xC4\xA5" + struct.pack("<H", len(body))
    h += struct.pack("<H", crc16(h))
    return h + body + struct.pack("<H", crc16(body))


WORKED = ("020A+10000+00000+00000+00000+001234-005678-150000+01234000000310000ABCD\n"
          "0BMISSING000000310000ABCE\n0000")
assert hexs(crc16(WORKED.encode()), 4) == "1D7D", "CRC-16/ARC does not match the reference example"
for opts in (0x0001, 0x1001, 0x0801, 0x1801, 0x0003, 0x0005, 0x0009, 0x100F):
    ob = option_byte(opts)
    put("fuzz_tx_reply", "sim_tx_%04X" % opts, bytes([ob]) + ndi_reply(tx_payload(opts)))
    put("fuzz_tx_reply", "sim_tx_%04X_payload" % opts, bytes([ob | 0x80]) + tx_payload(opts).encode())
    put("fuzz_bx_reply", "sim_bx_%04X" % opts, bytes([ob]) + bx_frame(bx_body(opts)))
    put("fuzz_bx_reply", "sim_bx_%04X_body" % opts, bytes([ob | 0x80]) + bx_body(opts))
put("fuzz_tx_reply", "reference_worked_example", b"\x00" + ndi_reply(WORKED))
put("fuzz_tx_reply", "disabled_unoccupied", b"\x00" + ndi_reply(
    "030ADISABLED0000001100000010\n0BUNOCCUPIED0000000000000011\n0CUNOCCUPIED\n0080"))
put("fuzz_tx_reply", "error_reply", b"\x00" + ndi_reply("ERROR0C"))
put("fuzz_tx_reply", "warning_reply", b"\x00" + ndi_reply("WARNING02"))
put("fuzz_bx_reply", "ascii_error_to_bx", b"\x00" + ndi_reply("ERROR01"))
put("fuzz_bx_reply", "disabled_handle", b"\x00" + bx_frame(b"\x01\x0A\x04\x00\x00"))

# The framer sees what a poll loop reads: replies back to back, split anywhere.
stream = (ndi_reply("OKAY") + ndi_reply(tx_payload(0x1001)) + bx_frame(bx_body(0x1001)) +
          ndi_reply("ERROR0C") + b"RESETBE6F\r" + bx_frame(bx_body(0x0001)))
put("fuzz_reply_framer", "session_stream", b"\x05" + stream)
put("fuzz_reply_framer", "bad_header_crc", b"\x11" + b"\xC4\xA5\x10\x00\x00\x00" + ndi_reply("OKAY"))
put("fuzz_reply_framer", "tx_only", b"\x00" + ndi_reply(tx_payload(0x0001)) * 3)

# --- EKI records (write_state() layout) -----------------------------------------------------------


def cbstate(i, ev, text=""):
    return ('<CbState Id="%d" Event="%s" Text="%s" X="812.3456" Y="-120.0000" Z="1004.5000" '
            'A="179.9999" B="-0.0001" C="-179.5000" A1="-8.4012" A2="-85.1200" A3="95.3300" '
            'A4="0.0000" A5="-10.2100" A6="8.4012"/>' % (i, ev, text))


put("fuzz_eki_stream", "state_sequence", "\x03" + cbstate(1, "accepted") + "\r\n" +
    cbstate(1, "started") + "\r\n" + cbstate(1, "reached") + "\r\n")
put("fuzz_eki_stream", "error_with_text", "\x07" + cbstate(2, "error", "KSS01234 &amp; &quot;x&quot;"))
put("fuzz_eki_stream", "declaration_and_element", "\x01" +
    '<?xml version="1.0"?><CbState Id="3" Event="reached">text</CbState >\n<CbStop Id="4"/>')
put("fuzz_eki_stream", "move_record", "\x00" +
    '<CbMove Id="5" Type="2" X="500.0000" Y="0.0000" Z="800.0000" A="0.0000" B="90.0000" '
    'C="0.0000" Vel="250.0000" Acc="1000.0000" Blend="0.0000" Tool="1" Base="0"/>')

# --- JSON-RPC -------------------------------------------------------------------------------------
REQ = [
    '{"jsonrpc":"2.0","id":1,"method":"auth","params":{"token":"fuzz-token-0123456789"}}',
    '{"jsonrpc":"2.0","id":2,"method":"ping"}',
    '{"jsonrpc":"2.0","id":"s","method":"subscribe","params":{"topics":["samples","metrics"]}}',
    '{"jsonrpc":"2.0","id":3,"method":"runs.list","params":{"limit":10,"offset":0}}',
    '{"jsonrpc":"2.0","id":4,"method":"move","params":{"target":[500,0,800,0,90,0],'
    '"velocity":25.5,"lin":true,"name":"p1"}}',
    '{"jsonrpc":"2.0","method":"ping"}',
    '[{"jsonrpc":"2.0","id":5,"method":"echo","params":{"a":[1,2.5,"x",null,true]}},'
    '{"jsonrpc":"2.0","method":"ping"},7,{"jsonrpc":"2.0","id":null,"method":"internal"}]',
    '{"jsonrpc":"2.0","id":6,"method":"run.start","params":{"test":"pose"}}',
]
put("fuzz_json_rpc", "session_unix", "\x01" + "\n".join(REQ) + "\n")
put("fuzz_json_rpc", "session_tcp_auth", "\x00" + "\r\n".join(REQ) + "\r\n")
put("fuzz_json_rpc", "errors", "\x03" + '{"jsonrpc":"2.0","id":1,"method":"ping"\n'
    '[]\n{"jsonrpc":"1.0","id":1,"method":"ping"}\n{"jsonrpc":"2.0","id":[1],"method":"x"}\n'
    '{"jsonrpc":"2.0","id":1,"method":"move","params":[1,2]}\n' + "x" * 80 + "\n"
    '{"jsonrpc":"2.0","id":1e999,"method":"ping"}\n')
put("fuzz_line_framer", "requests", "\x20\x05" + "\n".join(REQ[:3]) + "\n")
put("fuzz_line_framer", "crlf_and_long", "\x08\x09" + "ab\r\ncdefghijk\r\n\r\n" + "y" * 40 + "\nz")

# --- configuration --------------------------------------------------------------------------------
for name in ("sim.json", "cell.example.json"):
    os.makedirs(os.path.join(CORPUS, "fuzz_config"), exist_ok=True)
    shutil.copy(os.path.join(ROOT, "config", name), os.path.join(CORPUS, "fuzz_config", name))

# --- inputs the fuzzers found (kept so the corpus replay covers the fixes) ------------------------
put("fuzz_bx_reply", "found_ascii_payload_ok", b"\x29\x00ERROR016BC2\r")
put("fuzz_eki_stream", "found_complete_record_over_limit", "\x03" + cbstate(1, "accepted", "x" * 200))
put("fuzz_config", "found_number_overflow.json", '{"daemon": {"state_dir": 9001e999}}')
put("fuzz_config", "nested_65_levels.json", '{"comment": ' + "[" * 64 + "]" * 64 + "}")
put("fuzz_json_rpc", "nested_65_levels", "\x01" + '{"jsonrpc":"2.0","id":1,"method":"echo","params":{"a":' +
    "[" * 63 + "]" * 63 + "}}\n")
