"""roomcatd's answers as plain Python objects (proto/roomcat/v1/session.proto)."""

import dataclasses
from typing import Dict, List


@dataclasses.dataclass
class Distribution:
    """One modality's answer: category -> probability in the dictionary's
    category order; `reason` says why when `available` is False."""

    probabilities: Dict[str, float]
    map_category: str
    available: bool
    reason: str

    @classmethod
    def from_proto(cls, d):
        return cls({p.category: p.probability for p in d.probabilities}, d.map_category,
                   d.available, d.reason)


@dataclasses.dataclass
class Answer:
    """A progressive or final categorization."""

    laser: Distribution
    vision: Distribution
    fused: Distribution
    dictionary_version: str
    lmvgs: int
    images: int
    latency_ms: float
    laser_weight: float
    warnings: List[str]

    @classmethod
    def from_proto(cls, c):
        return cls(Distribution.from_proto(c.laser), Distribution.from_proto(c.vision),
                   Distribution.from_proto(c.fused), c.dictionary_version, c.lmvgs, c.images,
                   c.latency_ms, c.laser_weight, list(c.warnings))

    @property
    def category(self):
        """The fused answer's most probable category."""
        return self.fused.map_category


@dataclasses.dataclass
class SessionResult:
    """What one Session gave: the session id the server used, the dictionary
    version it opened on, every progressive answer in order, the final one."""

    session_id: str
    dictionary_version: str
    progress: List[Answer]
    final: Answer
