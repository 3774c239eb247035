"""The `deorbit ground ...` commands: run the Yamcs ground station, send a telecommand, read telemetry.

Standard library only at the top (and the shared CLI helpers). Registered in :data:`deorbit.cli.COMMANDS`.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import time
from pathlib import Path

from deorbit.cli_helpers import finite_float, port

DEFAULT_URL = "http://127.0.0.1:8090/"
VERIFICATION_TIMEOUT_S = 10.0
MAX_TIMEOUT_S = 3600.0
MAX_SEQUENCE_FILE_BYTES = 4096
MAX_TM_LIMIT = 10_000
EXIT_REFUSED = 1
"""`ground send`: the spacecraft refused or failed the command."""
EXIT_NOT_VERIFIED = 3
"""`ground send`: released, but no verification report came within --timeout-s (the command may still run)."""
_WATCH_INTERVAL_S = 0.5
_PARAMETER_CHARS = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./")


def url(text: str) -> str:
    """A Yamcs address: ``http://HOST[:PORT][/]`` (argparse type; the message names what is allowed)."""
    import argparse
    import urllib.parse

    allowed = "allowed: an http:// address such as http://127.0.0.1:8090/"
    try:
        parts = urllib.parse.urlsplit(text)
        parts.port  # noqa: B018 - raises ValueError for a port that is not a number in range
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"{text!r} is not an address ({err}); {allowed}") from None
    if parts.scheme not in ("http", "https") or not parts.hostname:
        raise argparse.ArgumentTypeError(f"{text!r} is not an address; {allowed}")
    if any(c.isspace() for c in text) or parts.query or parts.fragment:
        raise argparse.ArgumentTypeError(f"{text!r} is not an address; {allowed}")
    return text


def _key_id(text: str) -> int:
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
    if not 0 <= value <= 0xFFFF:
        raise argparse.ArgumentTypeError(f"must be in [0, 65535], got {value}")
    return value


def _timeout(text: str) -> float:
    import argparse

    value = finite_float(text)
    if not 0.0 < value <= MAX_TIMEOUT_S:
        raise argparse.ArgumentTypeError(f"must be in (0, {MAX_TIMEOUT_S:g}] s, got {value:g}")
    return value


def _limit(text: str) -> int:
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
    if not 1 <= value <= MAX_TM_LIMIT:
        raise argparse.ArgumentTypeError(f"must be in [1, {MAX_TM_LIMIT}], got {value}")
    return value


def _parameter(text: str) -> str:
    import argparse

    name = text if text.startswith("/") else "/" + text
    if len(name) > 256 or not set(name) <= _PARAMETER_CHARS or "//" in name or name.endswith("/"):
        raise argparse.ArgumentTypeError(f"{text!r} is not a parameter name; allowed: a qualified name of "
                                         "letters, digits and _ - . / such as /D3/power/battery_voltage_V")
    return name


def default_sequence_file(key: bytes) -> Path:
    """Where `ground send` keeps the next sequence number of a key when --sequence-file is not given: the
    user's state directory (``$XDG_STATE_HOME``, else ``~/.local/state``), one file per key (named by a
    digest of the key, never the key)."""
    import hashlib

    base = os.environ.get("XDG_STATE_HOME") or os.path.join(os.path.expanduser("~"), ".local", "state")
    return Path(base) / "deorbit" / f"link-{hashlib.sha256(key).hexdigest()[:16]}.seq"


def add_ground(p) -> None:
    from deorbit.ground import ports as d

    gsub = p.add_subparsers(dest="ground_command", metavar="{up,send,tm}", required=True)

    up = gsub.add_parser("up", help="start Yamcs with the D3 mission database on loopback (until Ctrl-C)")
    up.add_argument("--port", type=port, default=d.DEFAULT_HTTP_PORT,
                    help=f"Yamcs web and HTTP API port (default {d.DEFAULT_HTTP_PORT})")
    up.add_argument("--tm-port", type=port, default=d.DEFAULT_TM_PORT,
                    help=f"UDP port receiving telemetry from the spacecraft (default {d.DEFAULT_TM_PORT})")
    up.add_argument("--tc-port", type=port, default=d.DEFAULT_TC_PORT,
                    help=f"spacecraft UDP port telecommands are sent to (default {d.DEFAULT_TC_PORT})")
    up.add_argument("--data-dir", help="keep the configuration, archive and yamcs.log here "
                    "(default: a temporary directory, removed at exit)")
    up.set_defaults(func=_cmd_up)

    send = gsub.add_parser("send", help="build an authenticated telecommand and release it through Yamcs",
                           description="Exit status: 0 completed on board, 1 refused or failed on board, "
                                       f"2 usage error, {EXIT_NOT_VERIFIED} released but not verified within "
                                       "--timeout-s.")
    send.add_argument("--url", type=url, default=DEFAULT_URL, help=f"Yamcs address (default {DEFAULT_URL})")
    send.add_argument("--key-file", required=True,
                      help="shared link key: a file of hex digits (>= 16 bytes), e.g. scenarios/d3/dev-link.key")
    send.add_argument("--key-id", type=_key_id, default=1, help="security parameter index of the key (default 1)")
    send.add_argument("--sequence-file", help="next anti-replay sequence number, kept between calls (default: "
                      "one file per key in ~/.local/state/deorbit/)")
    send.add_argument("--timeout-s", type=_timeout, default=VERIFICATION_TIMEOUT_S,
                      help=f"wait this long for the completion report (default {VERIFICATION_TIMEOUT_S:g} s)")
    send.add_argument("--no-wait", action="store_true", help="do not wait for the completion report")
    csub = send.add_subparsers(dest="tc", metavar="COMMAND", required=True)
    c = csub.add_parser("set-target", help="SET_DEORBIT_TARGET latitude longitude (deg, geodetic)")
    c.add_argument("latitude_deg", type=finite_float)
    c.add_argument("longitude_deg", type=finite_float)
    c = csub.add_parser("request-telemetry", help="TC[3,27] one-shot report of housekeeping sets")
    c.add_argument("sets", nargs="+", help="power, deployer, adcs, navigation, errors, guidance, link")
    c = csub.add_parser("change-mode", help="CHANGE_MODE normal|debug|bare_bones")
    c.add_argument("mode")
    c = csub.add_parser("reset", help="RESET_MICROCONTROLLER (software restart)")
    c.add_argument("--watchdog", action="store_true", help="power cycle through the watchdog instead")
    c = csub.add_parser("bdot-gain", help="UPDATE_BDOT_GAIN k (A m^2 s / T)")
    c.add_argument("gain", type=finite_float)
    c = csub.add_parser("lqr-weights", help="UPDATE_LQR_WEIGHTS q1 q2 q3 q4 r (the tracker's LQR weights)")
    c.add_argument("weights", type=finite_float, nargs=5, metavar="W")
    send.set_defaults(func=_cmd_send)

    tm = gsub.add_parser("tm", help="archived values of a parameter, e.g. /D3/power/battery_voltage_V or "
                         "/D3/link/last_sequence_ground")
    tm.add_argument("parameter", type=_parameter,
                    help="qualified name (see the Yamcs web page, or docs/operations.md)")
    tm.add_argument("--url", type=url, default=DEFAULT_URL, help=f"Yamcs address (default {DEFAULT_URL})")
    tm.add_argument("--limit", type=_limit, default=20, help=f"newest values to print (default 20, at most "
                    f"{MAX_TM_LIMIT})")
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


def _read_sequence(path: Path) -> int | None:
    """The number kept in a sequence file (None if there is none); :class:`InputError` naming the flag."""
    from deorbit.errors import InputError
    from deorbit.fsw.auth import SEQUENCE_MAX

    what = f"--sequence-file {str(path)!r}"
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_SEQUENCE_FILE_BYTES + 1)
    except FileNotFoundError:
        return None
    except OSError as err:
        raise InputError(f"{what}: cannot read it: {err.strerror or err}") from None
    expected = f'is not {{"next_sequence": N}} with N an integer in [1, {SEQUENCE_MAX}]'
    if len(data) > MAX_SEQUENCE_FILE_BYTES:
        raise InputError(f"{what} {expected} (it is larger than {MAX_SEQUENCE_FILE_BYTES} bytes)")
    try:
        value = json.loads(data.decode("utf-8"), parse_float=str, parse_constant=str)["next_sequence"]
    except (ValueError, KeyError, TypeError, UnicodeDecodeError, RecursionError):
        raise InputError(f"{what} {expected}") from None
    if type(value) is not int or not 1 <= value <= SEQUENCE_MAX:  # not "5", 1.5, true, 1e400
        raise InputError(f"{what} {expected}, got next_sequence = {value!r}")
    return value


def _write_sequence(path: Path, next_sequence: int) -> None:
    from deorbit.errors import InputError

    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(json.dumps({"next_sequence": next_sequence}) + "\n", encoding="utf-8")
        os.replace(tmp, path)
    except OSError as err:
        raise InputError(f"--sequence-file {str(path)!r}: cannot write it: {err.strerror or err}") from None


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


def _next_sequence(operator, path: Path) -> tuple[int, str]:
    """The number to use: the sequence file's, moved past the spacecraft's last accepted number of the
    ground source when the link telemetry shows one the file is behind, or back to just after it when the
    file is beyond the acceptance window (a new spacecraft: a new mission run). (number, note)."""
    from deorbit.fsw.auth import DEFAULT_WINDOW
    from deorbit.ground.yamcs_mdb import LAST_SEQUENCE_GROUND

    saved = _read_sequence(path)
    current = saved or 1
    row = operator.latest(LAST_SEQUENCE_GROUND)
    if row is None or type(row.get("value")) is not int:
        return current, ""
    last = row["value"]
    if current <= last:
        return last + 1, f"the spacecraft has accepted up to {last}: sequence {last + 1} (the file said {current})"
    if current > last + DEFAULT_WINDOW:
        return last + 1, (f"the spacecraft has accepted up to {last} and takes at most {DEFAULT_WINDOW} more: "
                          f"sequence {last + 1} (the file said {current}; a new mission run?)")
    return current, ""


def _cmd_send(args) -> int:
    from deorbit.ground.commands import GroundLink, read_key_file, request_id_of_tc
    from deorbit.ground.yamcs import VerificationTimeout, YamcsOperator

    key = read_key_file(args.key_file)
    seq_path = Path(args.sequence_file) if args.sequence_file else default_sequence_file(key)
    _read_sequence(seq_path)  # a bad file is refused before Yamcs is asked anything
    _build(args, GroundLink(key, key_id=args.key_id))  # arguments checked before any number is used
    operator = YamcsOperator(args.url)
    sequence, note = _next_sequence(operator, seq_path)
    if note:
        print(f"note: {note}", flush=True)
    link = GroundLink(key, key_id=args.key_id, next_sequence=sequence)
    packet = _build(args, link)
    # the number is spent before the packet leaves: a lost packet is never re-sent with the same number
    _write_sequence(seq_path, link.next_sequence)
    record = operator.release(packet, comment=f"deorbit ground send {args.tc}")
    request_id = request_id_of_tc(packet)
    print(f"released {args.tc} as Yamcs command {record.get('id', '?')}, sequence {sequence}, "
          f"request id 0x{request_id:08X}", flush=True)
    if args.no_wait:
        return 0
    try:
        stage, outcome = operator.wait_command(str(record.get("id", "")), request_id, args.timeout_s)
    except VerificationTimeout as late:
        print(f"not verified: {late}", file=sys.stderr)
        return EXIT_NOT_VERIFIED
    print(f"{stage}: {outcome}")
    return 0 if outcome == "ok" else EXIT_REFUSED


def _cmd_tm(args) -> int:
    from deorbit.ground.yamcs import YamcsOperator

    rows = YamcsOperator(args.url).parameter_history(args.parameter, limit=args.limit)
    for row in reversed(rows):
        if args.json:
            print(json.dumps(row))
        else:
            stamp = time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime(row["time_unix_s"]))
            print(f"{stamp}.{round(row['time_unix_s'] * 1000) % 1000:03d}Z  {row['value']}")
    return 0
