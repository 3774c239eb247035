"""Packet-level authentication of telecommands: truncated HMAC-SHA256 and an anti-replay window.

In the spirit of CCSDS Space Data Link Security (authentication-only service), but applied to each
space packet rather than to transfer frames. The application data of every telecommand is::

    | SPI u16 | sequence u32 | command arguments ... | MAC (16 bytes) |

* SPI (security parameter index) selects the shared key on board.
* The sequence number is the anti-replay counter, independent of the 14-bit CCSDS sequence count.
* MAC = the first 16 bytes of HMAC-SHA256(key, all packet bytes from the first byte of the primary
  header up to and including the last argument byte), i.e. primary header, PUS secondary header, SPI,
  sequence number and arguments. The packet error control (CRC-16) follows the MAC and is not covered.

Limits (honest): no encryption, no key management, rekeying or over-the-air key upload; the on-board
"last accepted" counter must survive resets (a reset that rewinds it re-opens old commands to replay):
the flight software keeps it in the retained-state record and rebuilds the window from it at every boot
(:mod:`deorbit.fsw.onboard`); the counter is 32 bits and the link must be rekeyed before it wraps.
"""

from __future__ import annotations

import hashlib
import hmac
import struct

MAC_LEN = 16
"""Bytes of the truncated HMAC-SHA256 tag."""
SECURITY_HEADER_FORMAT = "!HI"
SECURITY_HEADER_LEN = struct.calcsize(SECURITY_HEADER_FORMAT)
MIN_KEY_LEN = 16
SEQUENCE_MAX = 2**32 - 1
DEFAULT_WINDOW = 64


def compute_mac(key: bytes, covered: bytes) -> bytes:
    """Truncated HMAC-SHA256 over ``covered``."""
    return hmac.new(key, covered, hashlib.sha256).digest()[:MAC_LEN]


def mac_matches(key: bytes, covered: bytes, tag: bytes) -> bool:
    """Constant-time comparison of the expected and the received tag."""
    return hmac.compare_digest(compute_mac(key, covered), tag)


def check_key(key: bytes) -> bytes:
    if not isinstance(key, bytes | bytearray) or len(key) < MIN_KEY_LEN:
        raise ValueError(f"authentication key must be at least {MIN_KEY_LEN} bytes")
    return bytes(key)


class ReplayWindow:
    """Accepts a sequence number s only if last < s <= last + window; ``commit`` advances ``last``.

    The check and the commit are separate so that a packet whose MAC fails never moves the window.
    """

    def __init__(self, window: int = DEFAULT_WINDOW, last_accepted: int = 0) -> None:
        if not 1 <= window <= SEQUENCE_MAX:
            raise ValueError(f"window must be in [1, {SEQUENCE_MAX}], got {window}")
        if not 0 <= last_accepted <= SEQUENCE_MAX:
            raise ValueError(f"last_accepted must be in [0, {SEQUENCE_MAX}], got {last_accepted}")
        self.window = window
        self.last_accepted = last_accepted

    def classify(self, sequence: int) -> str:
        """'ok', 'not_newer' (replayed or old) or 'too_far' (beyond the window)."""
        if sequence <= self.last_accepted:
            return "not_newer"
        if sequence > self.last_accepted + self.window:
            return "too_far"
        return "ok"

    def commit(self, sequence: int) -> None:
        if self.classify(sequence) != "ok":
            raise ValueError(f"sequence {sequence} is not acceptable after {self.last_accepted}")
        self.last_accepted = sequence
