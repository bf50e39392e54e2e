"""The Mimesis Model: motion primitives as left-to-right HMMs (proto symbols).

Train one :class:`LeftToRightHMM` per primitive, measure their distances
(Bhattacharyya, Huang 2013 Eq. 1-3), place them in a proto-symbol space (MDS,
Eq. 4), interpolate new proto symbols (Eq. 5-11), generate motions from them
(Sec. II-D), recognise motions (Inamura Eq. 5-6), build Inamura's motion elements and
discrete proto-symbols (Eq. 1-4, 7-11) and learn how a mixing
coefficient maps to a physical effect (Sec. II-E). Body-agnostic: nothing here
knows about robots.
"""

from .discrete import LeftToRightDHMM, ProtoSymbol
from .distance import bhattacharyya, distance_matrix, hmm_distance
from .effect import EffectModel
from .elements import MixtureCHMM, MotionElements
from .generation import generate
from .hmm import LeftToRightHMM
from .interpolation import interpolate
from .model_selection import StateSelection, select_n_states
from .proto_symbol import ProtoSymbolSpace
from .recognition import Recognition, recognize

__all__ = [
    "EffectModel",
    "LeftToRightDHMM",
    "LeftToRightHMM",
    "MixtureCHMM",
    "MotionElements",
    "ProtoSymbol",
    "ProtoSymbolSpace",
    "Recognition",
    "StateSelection",
    "bhattacharyya",
    "distance_matrix",
    "generate",
    "hmm_distance",
    "interpolate",
    "recognize",
    "select_n_states",
]
