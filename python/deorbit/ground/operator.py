"""The operator's Yamcs client (standard library only): release telecommands through Yamcs's HTTP API, follow
them in its command history (its verifiers match the spacecraft's service 1 reports to each command), read the
archived and current telemetry. Every answer is checked to be Yamcs's JSON: anything else (not reachable, no
answer in time, a server that is not Yamcs, a value of the wrong shape) is one :class:`GroundStationError`
naming the address."""

from __future__ import annotations

import contextlib
import json
import time
import urllib.error
import urllib.parse
import urllib.request

from deorbit.errors import DeorbitError
from deorbit.ground.ports import INSTANCE

HTTP_TIMEOUT_S = 10.0
_OPENER = urllib.request.build_opener(urllib.request.ProxyHandler({}))
"""Yamcs is asked directly, never through an HTTP proxy of the environment (``http_proxy``): the ground
station is on loopback."""
POLL_INTERVAL_S = 0.25


class GroundStationError(DeorbitError):
    """Yamcs cannot be started, is not reachable, or refused a request."""


VERIFICATION_WINDOW = 50
"""How many of the newest archived values of each verification parameter are looked at."""
MAX_RESPONSE_BYTES = 64 * 2**20
"""A Yamcs answer larger than this is not read (a server that is not Yamcs, or a runaway archive query)."""


class VerificationTimeout(GroundStationError):
    """A released telecommand got no final verification report in time; ``stage`` is the last stage
    reported for it (None: no report at all), ``request_id`` its request id."""

    def __init__(self, message: str, request_id: int, stage: str | None) -> None:
        super().__init__(message)
        self.request_id = request_id
        self.stage = stage


class YamcsOperator:
    """Minimal Yamcs HTTP client (standard library only): release telecommands, read telemetry."""

    def __init__(self, url: str, instance: str = INSTANCE, processor: str = "realtime") -> None:
        self.url = url
        self.base = url.rstrip("/") + "/api"
        self.instance = instance
        self.processor = processor

    def _request(self, method: str, path: str, body: dict | None = None, query: dict | None = None) -> dict:
        """One HTTP exchange; the answer must be a JSON object. :class:`GroundStationError` (one sentence
        naming the address) for anything else: not reachable, no answer in time, refused, not Yamcs."""
        import http.client

        url = self.base + urllib.parse.quote(path, safe="/:-_.~") + ("?" + urllib.parse.urlencode(query)
                                                                    if query else "")
        data = None if body is None else json.dumps(body).encode()
        where = f"the Yamcs address {self.url!r}"
        try:
            req = urllib.request.Request(url, data=data, method=method,
                                         headers={"Content-Type": "application/json"})
            with _OPENER.open(req, timeout=HTTP_TIMEOUT_S) as resp:
                raw = resp.read(MAX_RESPONSE_BYTES + 1)
        except urllib.error.HTTPError as err:
            try:
                detail = json.loads(err.read(4096).decode(errors="replace"))["msg"]
            except (ValueError, KeyError, TypeError, OSError):
                raise GroundStationError(f"{where} answered {method} {path} with HTTP {err.code} and no Yamcs "
                                         "error message: is it a Yamcs (`deorbit ground up`)?") from None
            raise GroundStationError(f"Yamcs refused {method} {path}: HTTP {err.code}: "
                                     f"{' '.join(str(detail).split())[:300]}") from None
        except urllib.error.URLError as err:
            raise GroundStationError(f"Yamcs is not reachable at {self.url!r}: {err.reason}") from None
        except TimeoutError:
            raise GroundStationError(f"{where} did not answer within {HTTP_TIMEOUT_S:g} s") from None
        except (http.client.HTTPException, OSError, ValueError) as err:
            raise GroundStationError(f"{where} gave no usable HTTP answer ({type(err).__name__}: {err})") from None
        if len(raw) > MAX_RESPONSE_BYTES:
            raise GroundStationError(f"{where} answered with more than {MAX_RESPONSE_BYTES // 2**20} MiB: "
                                     "is it a Yamcs?")
        if not raw:
            return {}
        try:
            found = json.loads(raw.decode("utf-8"))
        except (ValueError, UnicodeDecodeError, RecursionError):
            raise GroundStationError(f"{where} answered with something that is not JSON: is it a Yamcs "
                                     "(`deorbit ground up`)?") from None
        if not isinstance(found, dict):
            raise GroundStationError(f"{where} answered with a JSON {type(found).__name__}, not Yamcs's "
                                     "object: is it a Yamcs (`deorbit ground up`)?")
        return found

    def instance_state(self) -> str:
        return str(self._request("GET", f"/instances/{self.instance}").get("state", ""))

    def link_names(self) -> list[str]:
        links = self._request("GET", f"/links/{self.instance}").get("links", [])
        return [str(link.get("name")) for link in links if isinstance(link, dict)] if isinstance(links, list) else []

    def release(self, packet: bytes, comment: str | None = None) -> dict:
        """Issue ``/D3/AUTHENTICATED_TC`` with the packet bytes (and its sequence count, with which Yamcs's
        verifiers match the reports); returns Yamcs's command record."""
        from deorbit.ground.yamcs_mdb import COMMAND_NAME

        header = int.from_bytes(packet[:4].ljust(4, b"\0"), "big")  # the request id (its count: the low 14 bits)
        body: dict = {"args": {"packet": packet.hex(), "seq_count": header & 0x3FFF}, "origin": "deorbit"}
        if comment:
            body["comment"] = comment
        return self._request("POST", f"/processors/{self.instance}/{self.processor}/commands{COMMAND_NAME}", body)

    def parameter_history(self, name: str, start_unix_s: float | None = None, limit: int = 100) -> list[dict]:
        """Archived values of a parameter (newest first): each ``{"time_unix_s", "value", "raw"}``."""
        query: dict = {"limit": limit}
        if start_unix_s is not None:
            query["start"] = _iso(start_unix_s)
        found = self._request("GET", f"/archive/{self.instance}/parameters{name}", query=query)
        rows = found.get("parameter", [])
        if not isinstance(rows, list):
            raise GroundStationError(f"the answer of {self.url!r} for {name} is not a list of values: is it a Yamcs?")
        return [_value_row(p, self.url) for p in rows]

    def latest(self, name: str) -> dict | None:
        """The processor's current value of a parameter (None before the first sample)."""
        found = self._request("GET", f"/processors/{self.instance}/{self.processor}/parameters{name}")
        return _value_row(found, self.url) if "engValue" in found else None

    _VERIFICATION_PARAMETERS = (("completion", "/D3/completion_ok_request_id", None),
                                ("completion", "/D3/completion_failed_request_id", "/D3/completion_error"),
                                ("acceptance", "/D3/acceptance_failed_request_id", "/D3/acceptance_error"))
    _PROGRESS_PARAMETERS = (("start", "/D3/start_ok_request_id"), ("acceptance", "/D3/acceptance_ok_request_id"))

    def wait_verification(self, request_id: int, timeout_s: float = 10.0) -> tuple[str, str]:
        """(stage, outcome) of a telecommand once its completion or its refusal is reported, e.g.
        ``("completion", "ok")`` or ``("acceptance", "SEQUENCE_NOT_NEWER")``, matched by request id alone
        (a source's request ids are unique: its CCSDS count is its anti-replay number modulo 2^14, and every
        run has its own archive). For a command released here, :meth:`wait_command` (Yamcs's own matching,
        from the release on) is the one to use. :class:`VerificationTimeout` (with the last stage reported)."""
        deadline = time.monotonic() + timeout_s
        last_error: GroundStationError | None = None
        while True:
            try:
                found = self._find_verification(request_id)
            except GroundStationError as exc:  # a failed poll (Yamcs answers some archive reads made while
                last_error, found = exc, None  # it archives with HTTP 500) is tried again until the deadline
            if found is not None:
                return found
            if time.monotonic() >= deadline:
                break
            time.sleep(POLL_INTERVAL_S)
        stage = None
        with contextlib.suppress(GroundStationError):
            stage = self._progress(request_id)
        known = {None: "no report of it at all (is `deorbit mission ... --ground` running?)",
                 "acceptance": "it was accepted on board, no completion yet",
                 "start": "it was accepted and started on board, no completion yet"}[stage]
        raise VerificationTimeout(f"no completion or refusal report for request id 0x{request_id:08X} within "
                                  f"{timeout_s:g} s: {known}; it may still complete (watch "
                                  "`deorbit ground tm /D3/completion_ok_request_id`)"
                                  + (f"; the last failed poll: {last_error}" if last_error else ""),
                                  request_id, stage)

    def _find_verification(self, request_id: int) -> tuple[str, str] | None:
        for stage, id_param, code_param in self._VERIFICATION_PARAMETERS:
            rows = self.parameter_history(id_param, limit=VERIFICATION_WINDOW)
            match = [r for r in rows if r["value"] == request_id]
            if match:
                if code_param is None:
                    return stage, "ok"
                codes = [c for c in self.parameter_history(code_param, limit=VERIFICATION_WINDOW)
                         if c["time_unix_s"] == match[0]["time_unix_s"]]
                return stage, str(codes[0]["value"]) if codes else "failed"
        return None

    def _progress(self, request_id: int) -> str | None:
        for stage, id_param in self._PROGRESS_PARAMETERS:
            if any(r["value"] == request_id for r in self.parameter_history(id_param, limit=VERIFICATION_WINDOW)):
                return stage
        return None

    _STAGES = (("acceptance", "Verifier_Accepted"), ("start", "Verifier_Execution"),
               ("completion", "Verifier_Complete"))
    """Yamcs's verifier of each PUS stage (the mission database's VerifierSet)."""

    def command_status(self, command_id: str) -> dict[str, str]:
        """The attributes of a command in Yamcs's command history (string values), by name."""
        found = self._request("GET", f"/archive/{self.instance}/commands/{command_id}")
        attrs = found.get("attr", [])
        if not isinstance(attrs, list):
            raise GroundStationError(f"the answer of {self.url!r} for command {command_id} is not a command record")
        return {str(a.get("name")): str((a.get("value") or {}).get("stringValue", ""))
                for a in attrs if isinstance(a, dict) and isinstance(a.get("value"), dict)}

    def wait_command(self, command_id: str, request_id: int, timeout_s: float = 10.0) -> tuple[str, str]:
        """(stage, outcome) of a command released here, as Yamcs's verifiers matched the spacecraft's service 1
        reports to it (by its sequence count, from its release on; shown in the command history):
        ``("completion", "ok")``, or the stage that failed and its error code, e.g. ``("acceptance",
        "SEQUENCE_NOT_NEWER")``. :class:`VerificationTimeout` (with the last stage passed) on timeout."""
        deadline = time.monotonic() + timeout_s
        status: dict[str, str] = {}
        last_error: GroundStationError | None = None
        while True:
            try:
                status = self.command_status(command_id)
            except GroundStationError as exc:  # the record may not be archived yet; tried again
                last_error = exc
            done = status.get("CommandComplete_Status")
            if done == "OK":
                return "completion", "ok"
            if done == "NOK":
                stage = next((name for name, key in self._STAGES if status.get(f"{key}_Status") == "NOK"),
                             "completion")
                message = status.get("CommandComplete_Message", "")
                return stage, message.removeprefix("failed: ") or "failed"
            if time.monotonic() >= deadline:
                break
            time.sleep(POLL_INTERVAL_S)
        passed = [name for name, key in self._STAGES if status.get(f"{key}_Status") == "OK"]
        stage = passed[-1] if passed else None
        known = {None: "no report of it at all (is `deorbit mission ... --ground` running?)",
                 "acceptance": "it was accepted on board, no completion yet",
                 "start": "it was accepted and started on board, no completion yet"}[stage]
        raise VerificationTimeout(f"no completion or refusal of Yamcs command {command_id} (request id "
                                  f"0x{request_id:08X}) within {timeout_s:g} s: {known}; it may still complete "
                                  "(Yamcs's command history shows it)"
                                  + (f"; the last failed poll: {last_error}" if last_error and not status else ""),
                                  request_id, stage)

    def send(self, packet: bytes, timeout_s: float = 10.0, comment: str | None = None) -> tuple[str, str]:
        """Release a telecommand and wait for its verification (see :meth:`wait_command`)."""
        record = self.release(packet, comment)
        return self.wait_command(str(record.get("id", "")), int.from_bytes(packet[:4], "big"), timeout_s)


def _iso(t_unix_s: float) -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime(t_unix_s)) + f".{int(t_unix_s * 1000) % 1000:03d}Z"


def _plain_value(v: dict):
    kind = v.get("type", "")
    if kind == "ENUMERATED":
        return v.get("stringValue")
    for key in ("floatValue", "doubleValue", "uint32Value", "sint32Value", "uint64Value", "sint64Value",
                "stringValue", "booleanValue", "binaryValue"):
        if key in v:
            value = v[key]
            return int(value) if key.endswith(("64Value", "32Value")) else value
    return v


def _parse_iso(text: str) -> float:
    import datetime

    return datetime.datetime.fromisoformat(text).timestamp()


def _value_row(p: object, url: str = "") -> dict:
    try:
        assert isinstance(p, dict)
        eng, raw = p.get("engValue", {}), p.get("rawValue", {})
        assert isinstance(eng, dict) and isinstance(raw, dict)
        return {"time_unix_s": _parse_iso(p["generationTime"]), "value": _plain_value(eng), "raw": _plain_value(raw)}
    except (AssertionError, KeyError, TypeError, ValueError):
        raise GroundStationError(f"{url!r} answered with a parameter value Yamcs would not send: is it a "
                                 "Yamcs?") from None
