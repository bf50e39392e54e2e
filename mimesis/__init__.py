"""The Mimesis Model: motion primitives as left-to-right HMMs (proto symbols).

Train one :class:`LeftToRightHMM` per primitive, measure their distances
(Bhattacharyya, Huang 2013 Eq. 1-3), place them in a proto-symbol space (MDS,
Eq. 4), interpolate new proto symbols (Eq. 5-11), generate motions from them
(Sec. II-D), recognise motions (Inamura Eq. 5-6), build Inamura's motion elements and
discrete proto-symbols (Eq. 1-4, 7-11) and learn how a mixing
coefficient maps to a physical effect (Sec. II-E), over two or four proto
symbols (:mod:`.family`), and instruct a mixture in words (:mod:`.instruction`).
Body-agnostic: nothing here knows about robots or about one data set (the
demonstrations loader takes the folder and the joint names as arguments). The
analyses the book reports live beside the methods: :mod:`mimesis.interpolation`
(stay times along c, the Eq. 8 interval, the Eq. 11 variance ratio),
:mod:`mimesis.model_selection` (the one-standard-error rule, leave-one-out
recognition), :mod:`mimesis.duration` (lengths of generated motions).
"""

from .discrete import LeftToRightDHMM, ProtoSymbol
from .distance import bhattacharyya, distance_matrix, hmm_distance
from .effect import EffectModel
from .elements import MixtureCHMM, MotionElements
from .family import BilinearSquare, Segment
from .generation import generate
from .hmm import LeftToRightHMM
from .instruction import InstructionError, LabelledSpace, parse
from .interpolation import interpolate
from .model_selection import StateSelection, select_n_states
from .proto_symbol import ProtoSymbolSpace
from .recognition import Recognition, recognize

__all__ = [
    "BilinearSquare",
    "EffectModel",
    "LeftToRightDHMM",
    "InstructionError",
    "LabelledSpace",
    "LeftToRightHMM",
    "MixtureCHMM",
    "MotionElements",
    "ProtoSymbol",
    "ProtoSymbolSpace",
    "Recognition",
    "Segment",
    "StateSelection",
    "bhattacharyya",
    "distance_matrix",
    "generate",
    "hmm_distance",
    "interpolate",
    "parse",
    "recognize",
    "select_n_states",
]
