"""The `deorbit ground ...` commands: run the Yamcs ground station, send a telecommand, read telemetry.

Standard library only at the top (the parsers are built at every start of `deorbit`).
"""

from __future__ import annotations

import json
import os
import signal
import sys
import time
from pathlib import Path

DEFAULT_URL = "http://127.0.0.1:8090/"
SEQUENCE_SUFFIX = ".seq"
VERIFICATION_TIMEOUT_S = 10.0
_WATCH_INTERVAL_S = 0.5


def _finite(text: str) -> float:
    from deorbit.cli import finite_float

    return finite_float(text)


def _port(text: str) -> int:
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"must be a port number in [1, 65535], got {value}")
    return value


def add_ground(sub) -> None:
    from deorbit.ground import ports as d

    p = sub.add_parser("ground", help="the Yamcs ground station: start it, send telecommands, read telemetry")
    gsub = p.add_subparsers(dest="ground_command", metavar="{up,send,tm}", required=True)

    up = gsub.add_parser("up", help="start Yamcs with the D3 mission database on loopback (until Ctrl-C)")
    up.add_argument("--port", type=_port, default=d.DEFAULT_HTTP_PORT,
                    help=f"Yamcs web and HTTP API port (default {d.DEFAULT_HTTP_PORT})")
    up.add_argument("--tm-port", type=_port, default=d.DEFAULT_TM_PORT,
                    help=f"UDP port receiving telemetry from the spacecraft (default {d.DEFAULT_TM_PORT})")
    up.add_argument("--tc-port", type=_port, default=d.DEFAULT_TC_PORT,
                    help=f"spacecraft UDP port telecommands are sent to (default {d.DEFAULT_TC_PORT})")
    up.add_argument("--data-dir", help="keep the configuration, archive and yamcs.log here "
                    "(default: a temporary directory, removed at exit)")
    up.set_defaults(func=_cmd_up)

    send = gsub.add_parser("send", help="build an authenticated telecommand and release it through Yamcs")
    send.add_argument("--url", default=DEFAULT_URL, help=f"Yamcs address (default {DEFAULT_URL})")
    send.add_argument("--key-file", required=True, help="shared link key: a file of hex digits (>= 16 bytes)")
    send.add_argument("--key-id", type=int, default=1, help="security parameter index of the key (default 1)")
    send.add_argument("--sequence-file", help="next anti-replay sequence number, kept between calls "
                      f"(default: the key file + '{SEQUENCE_SUFFIX}')")
    send.add_argument("--no-wait", action="store_true", help="do not wait for the completion report")
    csub = send.add_subparsers(dest="tc", metavar="COMMAND", required=True)
    c = csub.add_parser("set-target", help="SET_DEORBIT_TARGET latitude longitude (deg, geodetic)")
    c.add_argument("latitude_deg", type=_finite)
    c.add_argument("longitude_deg", type=_finite)
    c = csub.add_parser("request-telemetry", help="TC[3,27] one-shot report of housekeeping sets")
    c.add_argument("sets", nargs="+", help="power, deployer, adcs, navigation, errors, guidance")
    c = csub.add_parser("change-mode", help="CHANGE_MODE normal|debug|bare_bones")
    c.add_argument("mode")
    c = csub.add_parser("reset", help="RESET_MICROCONTROLLER (software restart)")
    c.add_argument("--watchdog", action="store_true", help="power cycle through the watchdog instead")
    c = csub.add_parser("bdot-gain", help="UPDATE_BDOT_GAIN k (A m^2 s / T)")
    c.add_argument("gain", type=_finite)
    c = csub.add_parser("lqr-weights", help="UPDATE_LQR_WEIGHTS q1 q2 q3 q4 r")
    c.add_argument("weights", type=_finite, nargs=5)
    send.set_defaults(func=_cmd_send)

    tm = gsub.add_parser("tm", help="archived values of a parameter, e.g. /D3/power/battery_voltage_V")
    tm.add_argument("parameter", help="qualified name (see the Yamcs web page, or docs/operations.md)")
    tm.add_argument("--url", default=DEFAULT_URL, help=f"Yamcs address (default {DEFAULT_URL})")
    tm.add_argument("--limit", type=int, default=20, help="newest values to print (default 20)")
    tm.add_argument("--json", action="store_true", help="one JSON object per line")
    tm.set_defaults(func=_cmd_tm)


def _cmd_up(args) -> int:
    from deorbit.ground.yamcs import GroundStation, StationPorts

    station = GroundStation(StationPorts(args.port, args.tm_port, args.tc_port), data_dir=args.data_dir)

    def _terminate(signum, frame):  # SIGTERM stops like Ctrl-C (and Ctrl-C works even if inherited ignored)
        raise KeyboardInterrupt

    previous = {sig: signal.signal(sig, _terminate) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        station.start()
        print(station.url, flush=True)
        print(f"telemetry in: udp://127.0.0.1:{station.ports.tm}  telecommands out: "
              f"udp://127.0.0.1:{station.ports.tc}", flush=True)
        print(f"Yamcs pid {station.pid}, up in {station.start_time_s:.1f} s; data: {station.data_dir}"
              + ("" if args.data_dir else " (temporary)") + "; Ctrl-C stops it", flush=True)
        while station.process is not None and station.process.poll() is None:
            time.sleep(_WATCH_INTERVAL_S)
        from deorbit.ground.yamcs import GroundStationError

        raise GroundStationError(f"Yamcs exited unexpectedly; see {station.log_file}:\n{station.log_tail()}")
    except KeyboardInterrupt:
        status = station.stop()
        print(f"deorbit: ground station stopped (Yamcs exit status {status})", file=sys.stderr)
        return 0
    finally:
        station.stop()
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _read_key(path: str) -> bytes:
    from deorbit.errors import InputError

    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as err:
        raise InputError(f"cannot read the key file {path!r}: {err.strerror}") from None
    try:
        return bytes.fromhex("".join(text.split()))
    except ValueError:
        raise InputError(f"key file {path!r} must hold hex digits only") from None


def _build(args, link):
    from deorbit.errors import InputError
    from deorbit.fsw.ids import HkSet, Mode, ResetKind

    def _enum(kind, text: str, what: str):
        try:
            return kind[text.upper().replace("-", "_")]
        except KeyError:
            allowed = ", ".join(m.name.lower() for m in kind)
            raise InputError(f"{what} = {text!r} is not allowed; allowed: {allowed}") from None

    if args.tc == "set-target":
        return link.set_deorbit_target(args.latitude_deg, args.longitude_deg)
    if args.tc == "request-telemetry":
        return link.request_telemetry([_enum(HkSet, s, "set") for s in args.sets])
    if args.tc == "change-mode":
        return link.change_mode(_enum(Mode, args.mode, "mode"))
    if args.tc == "reset":
        return link.reset_microcontroller(ResetKind.WATCHDOG if args.watchdog else ResetKind.SOFTWARE)
    if args.tc == "bdot-gain":
        return link.update_bdot_gain(args.gain)
    return link.update_lqr_weights(args.weights[:4], args.weights[4])


def _cmd_send(args) -> int:
    from deorbit.errors import InputError
    from deorbit.ground.commands import GroundLink, request_id_of_tc
    from deorbit.ground.yamcs import YamcsOperator

    seq_path = Path(args.sequence_file or args.key_file + SEQUENCE_SUFFIX)
    next_sequence = 1
    if seq_path.exists():
        try:
            next_sequence = int(json.loads(seq_path.read_text(encoding="utf-8"))["next_sequence"])
        except (ValueError, KeyError, TypeError):
            raise InputError(f"sequence file {str(seq_path)!r} is not {{\"next_sequence\": N}}") from None
    link = GroundLink(_read_key(args.key_file), key_id=args.key_id, next_sequence=next_sequence)
    packet = _build(args, link)
    # the number is spent before the packet leaves: a lost packet is never re-sent with the same number
    tmp = seq_path.with_name(seq_path.name + ".tmp")
    tmp.write_text(json.dumps({"next_sequence": link.next_sequence}) + "\n", encoding="utf-8")
    os.replace(tmp, seq_path)
    operator = YamcsOperator(args.url)
    mark = operator.verification_mark()
    record = operator.release(packet, comment=f"deorbit ground send {args.tc}")
    request_id = request_id_of_tc(packet)
    print(f"released {args.tc} as Yamcs command {record.get('id', '?')}, sequence {link.next_sequence - 1}, "
          f"request id 0x{request_id:08X}", flush=True)
    if args.no_wait:
        return 0
    stage, outcome = operator.wait_verification(request_id, VERIFICATION_TIMEOUT_S, mark)
    print(f"{stage}: {outcome}")
    return 0 if outcome == "ok" else 1


def _cmd_tm(args) -> int:
    from deorbit.ground.yamcs import YamcsOperator

    name = args.parameter if args.parameter.startswith("/") else "/" + args.parameter
    rows = YamcsOperator(args.url).parameter_history(name, limit=args.limit)
    for row in reversed(rows):
        if args.json:
            print(json.dumps(row))
        else:
            stamp = time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime(row["time_unix_s"]))
            print(f"{stamp}.{round(row['time_unix_s'] * 1000) % 1000:03d}Z  {row['value']}")
    return 0
