"""chute-web: the browser dashboard of chuted (python -m chute.web --help)."""
import argparse
import ipaddress
import logging
import socket
import sys
import webbrowser
from pathlib import Path

from aiohttp import web

import chute
from chute.client import stream_endpoint_of
from chute.curve_keys import CurveKeys
from chute.web.app import Gateway
from chute.web.escape import setup_logging
from chute.web.guard import new_token, read_or_make_token
from chute.web.upstream import Commands, StreamReader

log = logging.getLogger("chute.web")
BUILD_HINT = ("the dashboard's page is not built: build the target chute_web_page (cmake --build build; it needs "
              "node and npm, deploy/install-deps.sh) or give --static DIR")


def find_static():
    """The bundle: <build>/python/chute/web/static in a build tree, beside the
    package once installed; any `chute` folder on sys.path may hold it."""
    for folder in chute.__path__:
        candidate = Path(folder) / "web" / "static"
        if (candidate / "index.html").is_file():
            return candidate
    return None


def is_loopback(host):
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def parse(argv):
    p = argparse.ArgumentParser(prog="chute-web", description=(
        "A browser dashboard of chuted: serves one page that shows the runs and streams a run's profiles "
        "and traces, with its controls. Prints the URL to open, with the token it needs."))
    p.add_argument("--commands", default="tcp://127.0.0.1:5555", help="chuted's command endpoint")
    p.add_argument("--stream", help="chuted's stream endpoint (default: the command port + 1)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to serve on (default loopback; anything else is reachable by others: "
                        "the token is still needed, but the traffic is plain HTTP - prefer an SSH tunnel)")
    p.add_argument("--port", type=int, default=8765, help="port to serve on (0: any free one)")
    p.add_argument("--server-key", help="chuted's public CURVE key file (with --client-key)")
    p.add_argument("--client-key", help="this client's CURVE key pair file (chutectl keygen)")
    p.add_argument("--timeout", type=float, default=5.0, help="seconds to wait for chuted's replies")
    p.add_argument("--static", help="the built page's folder (default: found beside the package)")
    p.add_argument("--token-file", help="keep the token in this file (made, owner-only, when it does not exist), "
                                       "so that a restarted gateway takes the same one and open pages reconnect")
    p.add_argument("--open", action="store_true", help="open the URL in this machine's browser")
    args = p.parse_args(argv)
    if (args.server_key is None) != (args.client_key is None):
        p.error("--server-key and --client-key go together")
    return args


def main(argv=None):
    args = parse(argv)
    setup_logging()
    static = Path(args.static) if args.static else find_static()
    if static is None or not (static / "index.html").is_file():
        print(f"chute-web: {BUILD_HINT}", file=sys.stderr)
        return 2
    try:
        curve = CurveKeys.from_files(args.server_key, args.client_key) if args.server_key else None
    except (OSError, ValueError) as e:
        print(f"chute-web: {e}", file=sys.stderr)
        return 2
    stream = args.stream or stream_endpoint_of(args.commands)
    if not is_loopback(args.host):
        log.warning("serving on %s, not loopback: whoever reaches it and has the token can steer the runs, "
                    "and HTTP is not encrypted (server/README.md: an SSH tunnel instead)", args.host)
    # Bound here, so that port 0 is known before the URL is printed.
    family = socket.AF_INET6 if ":" in args.host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((args.host, args.port))
    except OSError as e:
        print(f"chute-web: cannot serve on {args.host}:{args.port}: {e}", file=sys.stderr)
        return 2
    port = sock.getsockname()[1]
    try:
        token = read_or_make_token(args.token_file) if args.token_file else new_token()
    except (OSError, ValueError) as e:
        print(f"chute-web: {e}", file=sys.stderr)
        return 2
    commands = Commands(args.commands, stream, curve, args.timeout)
    gateway = Gateway(token, static, commands, lambda on_message, on_welcome: StreamReader(
        stream, curve, on_message, on_welcome), port)
    shown = f"[{args.host}]" if ":" in args.host else args.host
    url = f"http://{shown}:{port}/?token={token}"
    print(f"chute-web: the dashboard of chuted at {args.commands} is at\n    {url}", flush=True)
    if args.open:
        webbrowser.open(url)
    web.run_app(gateway.make_app(), sock=sock, access_log=None, print=None, handle_signals=True,
                shutdown_timeout=5.0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
