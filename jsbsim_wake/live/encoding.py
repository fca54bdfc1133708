"""Blocks of telemetry rows -> the live messages, through the recorder's own encoders.

The live server sends exactly the messages a recording holds (same topics,
schemas, bytes): they come from :class:`~jsbsim_wake.record.encode_fast.FastBlockEncoder`
(its MCAP record headers are cut off).  What differs is
the rate, chosen per topic by how a viewer uses it:

* data topics (CDR state, wake, autopilot): every row, so that plots are
  those of the recording;
* visual topics (JSON ``/tf``, ``/scene``, ``/aircraft/<name>/fix``): the
  first row of each block only (the encoder's visual rows: a block spans
  ``1 / rate_hz`` of simulated time and starts on a multiple of its length,
  so these are the rows a recording at the same visual rate holds);
* ``/scene/aircraft`` (shapes that never change): once per simulated second,
  as in the recording, so that a client that joins late gets them soon.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from jsbsim_wake.record.blockfmt import MESSAGE_HEADER_BYTES
from jsbsim_wake.record.channels import message_encoding
from jsbsim_wake.record.encode import RunLayout
from jsbsim_wake.record.encode_fast import FastBlockEncoder
from jsbsim_wake.record.topics import AIRCRAFT_SCENE_TOPIC, EVENTS_TOPIC, SchemaName
from jsbsim_wake.telemetry import AC

LiveMessage = tuple[int, int, bytes]  #: (channel index into :attr:`LiveEncoder.topics`, log time ns, body)


@dataclass(frozen=True)
class ChannelSpec:
    """One channel as a recording declares it."""

    topic: str
    schema: SchemaName

    @property
    def visual(self) -> bool:
        """JSON topics are for the 3-D and map panels (sent at the block rate); CDR ones are data."""
        return message_encoding(self.schema) == "json"


class LiveEncoder:
    """Encodes the blocks of one run (``layout``) into live messages; build once per run."""

    def __init__(self, layout: RunLayout) -> None:
        self._layout = layout
        self.channels: tuple[ChannelSpec, ...] = tuple(ChannelSpec(t, SchemaName(s)) for t, s in layout.topics())
        self._index = {c.topic: i for i, c in enumerate(self.channels)}
        self._visual = np.array([c.visual for c in self.channels])
        self._shapes = self._index[AIRCRAFT_SCENE_TOPIC]
        self.events_channel = self._index[EVENTS_TOPIC]
        self._fast = FastBlockEncoder(layout, self._index)
        self._fast.warm_up()
        self._shapes_second = -math.inf   # simulated second whose shapes were sent last

    def encode(self, aircraft: np.ndarray, pairs: np.ndarray, filaments_ned_m: np.ndarray) -> list[LiveMessage]:
        """Messages of a block of rows (arrays shaped as for :meth:`BlockEncoder.encode`), in time order."""
        second = math.floor(aircraft[0, 0, AC.T_S] + 1e-9)
        send_shapes = second > self._shapes_second
        if send_shapes:
            self._shapes_second = second
        shapes = self._shapes
        out: list[LiveMessage] = []
        block = self._fast.encode(aircraft, pairs, filaments_ned_m)
        records = block.records
        ends = np.append(block.offsets[1:], len(records)).tolist()
        starts = (block.offsets + MESSAGE_HEADER_BYTES).tolist()
        for channel, t_ns, start, end in zip(block.channel_ids.tolist(), block.log_ns.tolist(), starts, ends):
            if channel == shapes and not send_shapes:
                continue
            out.append((channel, t_ns, bytes(records[start:end])))
        return out
