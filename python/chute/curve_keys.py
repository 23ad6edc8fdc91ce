"""The client's side of chuted's CURVE authentication (server/README.md,
Authentication), for chute.client: the key files `chutectl keygen` writes,
read as chutectl reads them (io/chute_files/key_file.cpp), and set on a
ZeroMQ socket before it connects.

    keys = CurveKeys.from_files("server.key.pub", "~/.config/chute/alice.key")
    Client("tcp://10.0.0.5:5555", curve=keys)
"""
import os
from dataclasses import dataclass

Z85 = set("0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ.-:+=^!/*?&<>()[]{}@%$#")


def is_z85_key(text):
    return len(text) == 40 and set(text) <= Z85


def read_key_file(path):
    """{"public": KEY, "secret": KEY or absent} of a key file; a bare key line
    counts as the public key (an allow-list's or a .pub's form). A line
    that is not a key raises ValueError naming the file and the line."""
    keys = {}
    with open(os.path.expanduser(path), encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            text = line.strip()
            # A comment is a whole line: '#' is in Z85's alphabet, so it may be in a key.
            if not text or text.startswith("#"):
                continue
            name, eq, value = text.partition("=")
            # Z85 has '=' in its alphabet: "name = key" only when the name is a word.
            if eq and name.strip() in ("public", "secret"):
                name, value = name.strip(), value.strip()
            else:
                name, value = "public", text
            if not is_z85_key(value):
                raise ValueError(f"{path}:{number}: not a CURVE key (40 characters of Z85, bare or as "
                                 "\"public = KEY\")")
            keys[name] = value
    if "public" not in keys:
        raise ValueError(f"{path}: no \"public = KEY\" line")
    return keys


@dataclass(frozen=True)
class CurveKeys:
    server_public: str
    client_public: str
    client_secret: str

    @classmethod
    def from_files(cls, server_key_file, client_key_file):
        """From the server's public key file and the client's key pair file."""
        server = read_key_file(server_key_file)["public"]
        mine = read_key_file(client_key_file)
        if "secret" not in mine:
            raise ValueError(f"{client_key_file}: holds no secret key (the client key is the key pair file)")
        return cls(server, mine["public"], mine["secret"])

    def apply(self, socket):
        """Makes `socket` (a pyzmq socket, not yet connected) a CURVE client of the server."""
        import zmq
        socket.setsockopt(zmq.CURVE_SERVERKEY, self.server_public.encode())
        socket.setsockopt(zmq.CURVE_PUBLICKEY, self.client_public.encode())
        socket.setsockopt(zmq.CURVE_SECRETKEY, self.client_secret.encode())
