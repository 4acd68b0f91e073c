"""The live runtime: a shared-memory sample ring, sources, classifier and localisation workers,
the result hub with odometry integration, a supervisor and MCAP recording (``feeler live``)."""

from feeler.runtime.access import make_keys
from feeler.runtime.child import ChildContext
from feeler.runtime.hub import Hub, HubClient, HubConfig, HubEndpoints, HubTimeout, Subscriber
from feeler.runtime.lean import compile_window_scorer
from feeler.runtime.localize import LocalizationWorker
from feeler.runtime.odometry import OdometryIntegrator, compose
from feeler.runtime.record import McapRecorder
from feeler.runtime.ring import (
    Chunk,
    RingReader,
    RingWriter,
    TornReadError,
    WriterGone,
    discard_segment,
)
from feeler.runtime.schema import BadMessage
from feeler.runtime.sources import RecordingSource, SerialSource, SoundcardSource, encode_frame
from feeler.runtime.supervisor import SourceSpec, Supervisor
from feeler.runtime.worker import ClassifierWorker, WorkerConfig

__all__ = [
    "BadMessage",
    "ChildContext",
    "Chunk",
    "ClassifierWorker",
    "Hub",
    "HubClient",
    "HubConfig",
    "HubEndpoints",
    "HubTimeout",
    "LocalizationWorker",
    "McapRecorder",
    "OdometryIntegrator",
    "RecordingSource",
    "RingReader",
    "RingWriter",
    "SerialSource",
    "SoundcardSource",
    "SourceSpec",
    "Subscriber",
    "Supervisor",
    "TornReadError",
    "WorkerConfig",
    "WriterGone",
    "compile_window_scorer",
    "compose",
    "discard_segment",
    "encode_frame",
    "make_keys",
]
