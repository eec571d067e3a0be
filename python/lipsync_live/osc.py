"""A small OSC 1.0 encoder and decoder (messages and bundles) and a UDP sender.

Only the argument types this package sends are encoded: ``f`` (float32), ``i`` (int32), ``s``
(string) and ``T``/``F`` (booleans); the decoder reads the same set plus ``d`` and ``h``.
Everything is big-endian, every field padded to a multiple of 4 bytes, as OSC 1.0 specifies.
"""

from __future__ import annotations

import socket
import struct
from typing import List, Sequence, Tuple, Union

from .errors import LipSyncError

Argument = Union[float, int, str, bool]
Message = Tuple[str, Sequence[Argument]]

#: OSC time tag meaning "immediately".
IMMEDIATELY = 1


def _padded_string(text: str) -> bytes:
    raw = text.encode("utf-8") + b"\0"
    return raw + b"\0" * (-len(raw) % 4)


def encode_message(address: str, arguments: Sequence[Argument] = ()) -> bytes:
    """One OSC message: address pattern, type tag string, arguments.

    Python ints become ``i``, floats ``f``, strings ``s``, booleans ``T``/``F`` (no payload).
    """
    if not address.startswith("/"):
        raise LipSyncError(f'an OSC address must start with "/" (got "{address}")')
    tags = ","
    payload = b""
    for argument in arguments:
        if isinstance(argument, bool):
            tags += "T" if argument else "F"
        elif isinstance(argument, int):
            tags += "i"
            payload += struct.pack(">i", argument)
        elif isinstance(argument, float):
            tags += "f"
            payload += struct.pack(">f", argument)
        elif isinstance(argument, str):
            tags += "s"
            payload += _padded_string(argument)
        else:
            raise LipSyncError(f"cannot send a {type(argument).__name__} over OSC")
    return _padded_string(address) + _padded_string(tags) + payload


def encode_bundle(messages: Sequence[Message], time_tag: int = IMMEDIATELY) -> bytes:
    """An OSC bundle of messages (``#bundle``, 64-bit NTP time tag, size-prefixed elements)."""
    out = _padded_string("#bundle") + struct.pack(">Q", time_tag)
    for address, arguments in messages:
        element = encode_message(address, arguments)
        out += struct.pack(">i", len(element)) + element
    return out


def _read_string(data: bytes, at: int) -> Tuple[str, int]:
    end = data.index(b"\0", at)
    text = data[at:end].decode("utf-8")
    return text, end + 1 + (-(end + 1 - at) % 4)


def decode_packet(data: bytes) -> List[Message]:
    """Decodes a message or a (possibly nested) bundle into a flat list of ``(address, arguments)``.

    Raises:
        LipSyncError: for a malformed packet.
    """
    try:
        if data.startswith(b"#bundle\0"):
            messages: List[Message] = []
            at = 16
            while at < len(data):
                (size,) = struct.unpack_from(">i", data, at)
                messages.extend(decode_packet(data[at + 4 : at + 4 + size]))
                at += 4 + size
            return messages
        address, at = _read_string(data, 0)
        tags, at = _read_string(data, at)
        arguments: List[Argument] = []
        for tag in tags[1:]:
            if tag == "f":
                arguments.append(struct.unpack_from(">f", data, at)[0])
                at += 4
            elif tag == "i":
                arguments.append(struct.unpack_from(">i", data, at)[0])
                at += 4
            elif tag == "d":
                arguments.append(struct.unpack_from(">d", data, at)[0])
                at += 8
            elif tag == "h":
                arguments.append(struct.unpack_from(">q", data, at)[0])
                at += 8
            elif tag == "s":
                text, at = _read_string(data, at)
                arguments.append(text)
            elif tag in "TF":
                arguments.append(tag == "T")
            else:
                raise LipSyncError(f'unsupported OSC type tag "{tag}"')
        return [(address, arguments)]
    except (struct.error, ValueError, UnicodeDecodeError) as error:
        raise LipSyncError(f"malformed OSC packet ({error})") from None


def parse_host_port(text: str) -> Tuple[str, int]:
    """``HOST:PORT`` (``[v6]:PORT`` for IPv6) to a pair.

    Raises:
        LipSyncError: when the text is not HOST:PORT with a port in 1 ... 65535.
    """
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise LipSyncError(f'--osc needs HOST:PORT with a port in 1…65535 (got "{text}")')
    return host.strip("[]"), int(port)


class OscSender:
    """Sends OSC packets over UDP to one host and port.

    Args:
        host: Receiver host name or address.
        port: Receiver UDP port.
    """

    def __init__(self, host: str, port: int) -> None:
        try:
            infos = socket.getaddrinfo(host, port, type=socket.SOCK_DGRAM)
        except socket.gaierror as error:
            raise LipSyncError(f'cannot resolve OSC host "{host}" ({error.strerror})') from None
        family, kind, protocol, _, address = infos[0]
        self._socket = socket.socket(family, kind, protocol)
        self._address = address
        #: Packets sent so far.
        self.packets_sent = 0

    def send(self, packet: bytes) -> None:
        """Sends one packet; a receiver that is not listening yet is not an error (UDP)."""
        try:
            self._socket.sendto(packet, self._address)
        except ConnectionRefusedError:
            pass
        self.packets_sent += 1

    def close(self) -> None:
        """Closes the socket."""
        self._socket.close()
