"""Who may talk to the hub: private ``ipc://`` sockets by default, CURVE keys on a network.

By default the hub listens on ``ipc://`` sockets in a directory of mode 0700 (see
:class:`~feeler.runtime.hub.HubConfig`): the kernel lets only the user who started the run
(and root) connect. A hub on a non-loopback TCP address authenticates every peer with ZeroMQ's
CURVE security (:mod:`zmq.auth`): the hub holds a server key pair, and accepts only clients
whose public key is in the key directory's ``authorized`` folder; traffic is encrypted.

:func:`make_keys` makes such a directory::

    keys/                 mode 0700
      server.key          the hub's public key (clients need it)
      server.key_secret   the hub's key pair (stays on the robot)
      client.key          a client's public key
      client.key_secret   the client's key pair (copy it to the machine that connects)
      authorized/
        client.key        the public keys the hub accepts
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import zmq

from feeler.errors import ParameterError

__all__ = ["client_security", "make_keys", "server_security"]


def make_keys(directory: str | os.PathLike) -> Path:
    """Create a CURVE key directory (server and one client key pair, the client authorised).

    Raises
    ------
    ParameterError
        If ``directory`` exists and is not empty (keys are never overwritten).
    """
    import zmq.auth

    d = Path(directory)
    if d.exists() and any(d.iterdir()):
        raise ParameterError(f"{d}: already exists and is not empty; keys are never "
                             "overwritten")
    d.mkdir(mode=0o700, parents=True, exist_ok=True)
    os.chmod(d, 0o700)
    zmq.auth.create_certificates(d, "server")
    public, _ = zmq.auth.create_certificates(d, "client")
    (d / "authorized").mkdir(mode=0o700)
    shutil.copy(public, d / "authorized" / "client.key")
    return d


def _load(directory: str, name: str) -> tuple[bytes, bytes | None]:
    import zmq.auth

    path = Path(directory) / f"{name}.key_secret"
    if not path.is_file():
        path = Path(directory) / f"{name}.key"
    try:
        return zmq.auth.load_certificate(path)
    except (OSError, ValueError) as exc:
        raise ParameterError(f"{path}: not a CURVE key ({exc}); make a key directory with "
                             "'feeler live --make-keys DIR'") from None


def server_security(ctx: zmq.Context, sockets, config) -> tuple[str | None, object | None]:
    """Make ``sockets`` CURVE servers when ``config.keys`` is set; returns the server's public
    key (text) and the running authenticator (stop it on close), or ``(None, None)``."""
    if config.keys is None:
        return None, None
    from zmq.auth.thread import ThreadAuthenticator

    public, secret = _load(config.keys, "server")
    if secret is None:
        raise ParameterError(f"{config.keys}: server.key_secret is missing")
    authorized = Path(config.keys) / "authorized"
    if not authorized.is_dir():
        raise ParameterError(f"{authorized}: no such folder of authorised client keys")
    auth = ThreadAuthenticator(ctx)
    auth.start()
    auth.configure_curve(domain="*", location=str(authorized))
    for sock in sockets:
        sock.curve_secretkey = secret
        sock.curve_publickey = public
        sock.curve_server = True
    return public.decode("ascii"), auth


def client_security(sock: zmq.Socket, endpoints) -> None:
    """Make ``sock`` a CURVE client of the hub when its endpoints carry a server key (the
    client's key pair is ``client.key_secret`` in ``endpoints.keys``)."""
    if endpoints.server_key is None:
        return
    if endpoints.keys is None:
        raise ParameterError("the hub authenticates (CURVE): the client needs the key "
                             "directory (--keys)")
    public, secret = _load(endpoints.keys, "client")
    if secret is None:
        raise ParameterError(f"{endpoints.keys}: client.key_secret is missing")
    sock.curve_secretkey = secret
    sock.curve_publickey = public
    sock.curve_serverkey = endpoints.server_key.encode("ascii")
