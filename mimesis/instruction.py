"""Instructions in words: a labelled proto-symbol space and a small grammar (Huang Sec. I, IV).

Huang 2013 labels each proto symbol with its effect ("grasp low box", "grasp
high box") and proposes "a natural language interface allowing the adjustment
of the robot's motion": from the "grasp low box" motion, "not high enough, go
higher to grasp" should give "a motion closer to the motion labeled by 'grasp
high box'". The paper gives no grammar; this module fixes a small one (no
language model) and its meaning.

Grammar (case and punctuation ignored; a word is a run of letters, digits and
apostrophes, or a decimal number: "5", "3.5" and "höher" are words, unknown ones)::

    instruction := phrase ( ("," | "and" | "then") phrase )*
    phrase      := [filler] ( complaint | command )
    complaint   := "not" EFFECT "enough"        -- keep EFFECT's direction
                 | "too" EFFECT                 -- the opposite direction
    command     := [DEGREE] EFFECT [filler]      -- e.g. "go a bit higher to grasp"
    DEGREE      := "a bit" | "a little" | "slightly"          (step "a bit")
                 | "much" | "a lot" | "far" | "way"           (step "much")
    EFFECT      := one of :data:`EFFECT_WORDS` (higher, lower, bigger, smaller, wider, ...)

Complaints describe the motion, as a person watching it would: "not high enough"
(the hands stayed below the box: go higher), "too narrow" (the hands close too
far in: go wider). Filler words (:data:`FILLER`: "go", "to", "grasp", "the box",
...) carry no meaning. Every mention of one effect in an instruction must agree
in direction ("not high enough, go higher" is one move up; "too high, go higher"
is refused); an instruction may move several effects ("bigger and higher").
An unknown word raises :class:`InstructionError` listing the vocabulary; a
direction word that no effect label can support ("go left", "closer") raises too.

Meaning. Each proto symbol carries an effect label (:data:`EFFECT_WORDS` gives
each label an effect and a sign: "high" is height +, "small" is width -). A move
on an effect in direction s goes, in the parameters of the mixture family
(:mod:`mimesis.family`), straight toward the proto symbol whose label has that
effect and sign, so that its coefficient grows; the distance travelled is the
one at which the learned :class:`~mimesis.effect.EffectModel` predicts the
effect changed by the degree's step (:data:`STEPS`, centimetres stated in
advance). At the proto symbol itself, or past it (a mixture already
extrapolated beyond it), the move continues along the line from the oppositely
labelled proto symbol through it, up to :data:`EXTRAPOLATION_LIMIT` past the
proto symbol: extrapolation, with negative coefficients (warned, Huang
Sec. II-C), refused if it violates Eq. 8.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass

import numpy as np

from .checks import real_array

#: Effect words: the effect (an output name of the effect model) and the sign of the change.
EFFECT_WORDS = {
    "higher": ("height", 1), "high": ("height", 1), "up": ("height", 1),
    "lower": ("height", -1), "low": ("height", -1), "down": ("height", -1),
    "bigger": ("width", 1), "big": ("width", 1), "larger": ("width", 1),
    "large": ("width", 1), "wider": ("width", 1), "wide": ("width", 1),
    "smaller": ("width", -1), "small": ("width", -1), "narrower": ("width", -1),
    "narrow": ("width", -1),
}
#: Degree words and the step they name.
DEGREE_WORDS = {"bit": "a bit", "little": "a bit", "slightly": "a bit",
                "much": "much", "lot": "much", "far": "much", "way": "much"}
#: Stated steps of each degree, metres of predicted effect. Chosen before any result:
#: "a bit" is 2 cm (four steps of the 5 mm confirmation grid, a correction a person
#: makes when the hands nearly fit); a plain command 5 cm (a miss one sees at a
#: glance); "much" 10 cm (about a hand's width).
STEPS = {"a bit": 0.02, "": 0.05, "much": 0.10}
#: Words that carry no meaning here.
FILLER = frozenset("a an the go move make it its your you please to grasp grab box boxes "
                   "hands hand arms arm reach for try again get is was are do that this "
                   "one motion still so".split())
#: Direction words the grammar knows but no effect label can support.
UNSUPPORTED = frozenset("left right forward forwards backward backwards back front behind "
                        "closer nearer further farther sideways faster slower".split())
#: Words that join phrases.
JOINERS = frozenset({"and", "then"})
#: A word: a decimal number, or a run of letters, digits and apostrophes (not "_").
TOKEN = re.compile(r"\d+(?:\.\d+)+|(?:[^\W_]|')+")
#: How far past a proto symbol a move may go, in family parameters (extrapolation).
EXTRAPOLATION_LIMIT = 0.5
#: Points of each of the two scans that find how far a move goes (coarse, then the
#: bracketing interval; the last gap is interpolated linearly).
SCAN = 201


class InstructionError(ValueError):
    """An instruction that cannot be understood or carried out; the message says why."""


def vocabulary():
    """The understood words, sorted: effect, degree, joining and filler words."""
    return sorted(set(EFFECT_WORDS) | set(DEGREE_WORDS) | JOINERS | FILLER
                  | {"not", "too", "enough", "slightly"})


@dataclass(frozen=True)
class Instruction:
    """A parsed instruction: ``moves`` maps each effect to its sign (+1 or -1);
    ``degree`` is "a bit", "" (plain) or "much"."""

    text: str
    moves: dict
    degree: str

    @property
    def step(self):
        """The stated change of each moved effect, metres (:data:`STEPS`)."""
        return STEPS[self.degree]


def parse(text) -> Instruction:
    """Parse ``text`` by the module's grammar, or raise :class:`InstructionError` saying why."""
    if not isinstance(text, str):
        raise InstructionError(f"an instruction is a string; got {text!r}")
    tokens = TOKEN.findall(text.lower())
    if not tokens:
        raise InstructionError(f"empty instruction {text!r}; say e.g. 'go higher'")
    mentions, degrees = [], set()
    k = 0
    while k < len(tokens):
        word = tokens[k]
        if word in UNSUPPORTED:
            raise InstructionError(
                f"{text!r}: {word!r} is a direction no effect label supports; the labels "
                f"give only {sorted(EFFECT_WORDS)}")
        if word == "not":
            if (k + 2 >= len(tokens) or tokens[k + 1] not in EFFECT_WORDS
                    or tokens[k + 2] != "enough"):
                raise InstructionError(f"{text!r}: 'not' must be followed by an effect word and "
                                       "'enough', as in 'not high enough'")
            mentions.append((tokens[k + 1], 1))
            k += 3
            continue
        if word == "too":
            if k + 1 >= len(tokens) or tokens[k + 1] not in EFFECT_WORDS:
                raise InstructionError(f"{text!r}: 'too' must be followed by an effect word, "
                                       "as in 'too high'")
            mentions.append((tokens[k + 1], -1))
            k += 2
            continue
        if word in EFFECT_WORDS:
            mentions.append((word, 1))
        elif word in DEGREE_WORDS:
            degrees.add(DEGREE_WORDS[word])
        elif word not in FILLER and word not in JOINERS:
            raise InstructionError(f"{text!r}: unknown word {word!r}; understood words are "
                                   f"{vocabulary()}")
        k += 1
    if not mentions:
        raise InstructionError(f"{text!r} names no effect; say one of {sorted(EFFECT_WORDS)}")
    if len(degrees) > 1:
        raise InstructionError(f"{text!r} asks for both {sorted(degrees)} steps")
    moves, said = {}, {}
    for word, flip in mentions:
        effect, sign = EFFECT_WORDS[word]
        sign *= flip
        if moves.get(effect, sign) != sign:
            raise InstructionError(f"{text!r} contradicts itself on the {effect}: "
                                   f"{said[effect]!r} and {word!r}")
        moves[effect], said[effect] = sign, word
    return Instruction(text, moves, degrees.pop() if degrees else "")


@dataclass(frozen=True)
class Step:
    """One instruction carried out: coefficients and predicted effects before and after.

    ``toward`` names, per moved effect, the proto symbol the move went toward.
    """

    instruction: Instruction
    before: np.ndarray
    after: np.ndarray
    predicted_before: np.ndarray
    predicted_after: np.ndarray
    toward: dict


class LabelledSpace:
    """Proto symbols labelled with their effects, and the learned map to those effects.

    Parameters
    ----------
    names : sequence of str
        The proto symbols, in the order of the mixing coefficients.
    labels : dict
        name -> effect word of :data:`EFFECT_WORDS` (e.g. "small", "big", "low", "high").
    effect : fitted EffectModel
        Over a family of ``len(names)`` proto symbols.
    outputs : sequence of str
        The effect of each output of ``effect`` ("width", "height").
    durations : ndarray (m, N) or None
        Expected stay of each proto symbol in each state, frames (Eq. 5), to refuse
        coefficients that violate Eq. 8; ``None`` skips that check.

    Raises ``ValueError`` naming the argument for names listed twice, labels or outputs
    that do not match the effect model, or durations that are not a finite ``(m, N)``
    array.
    """

    def __init__(self, names, labels, effect, outputs, durations=None):
        self.names = list(names)
        twice = [n for k, n in enumerate(self.names) if n in self.names[:k]]
        if twice:
            raise ValueError(f"names must be distinct; {twice[0]!r} is listed twice in "
                             f"{self.names}")
        self.labels = dict(labels)
        self.effect = effect
        self.outputs = list(outputs)
        family = getattr(effect, "family_", None)
        if family is None:
            raise ValueError("effect must be a fitted EffectModel")
        if family.n_models != len(self.names):
            raise ValueError(f"the effect model mixes {family.n_models} proto symbols, got "
                             f"names {self.names}")
        if len(self.outputs) != effect.n_outputs_:
            raise ValueError(f"the effect model has {effect.n_outputs_} output(s), got names "
                             f"{self.outputs}")
        if set(self.labels) != set(self.names):
            raise ValueError(f"need one label per proto symbol {self.names}, got {self.labels}")
        self.targets = {}
        for name, word in self.labels.items():
            if word not in EFFECT_WORDS:
                raise ValueError(f"label {word!r} of {name!r} is not an effect word; choose "
                                 f"from {sorted(EFFECT_WORDS)}")
            effect_name, sign = EFFECT_WORDS[word]
            if effect_name not in self.outputs:
                raise ValueError(f"label {word!r} of {name!r} is about the {effect_name}, which "
                                 f"the effect model does not predict ({self.outputs})")
            if (effect_name, sign) in self.targets:
                raise ValueError(f"two proto symbols are labelled {effect_name} {sign:+d}")
            self.targets[effect_name, sign] = name
        self.family = family
        self.durations = None if durations is None else real_array(durations, "durations")
        if self.durations is not None:
            if self.durations.ndim != 2 or self.durations.shape[0] != len(self.names):
                raise ValueError(f"durations must be ({len(self.names)}, N): one row per proto "
                                 f"symbol, got shape {self.durations.shape}")
            if not np.isfinite(self.durations).all():
                raise ValueError(f"durations must be finite, got {self.durations.tolist()}")

    def supported_words(self):
        """The effect words this space's labels give a direction to."""
        return sorted(w for w, key in EFFECT_WORDS.items() if key in self.targets)

    def _check(self, coefficients):
        try:
            c = real_array(coefficients, "coefficients")
        except (TypeError, ValueError) as error:
            raise InstructionError(f"coefficients must be {len(self.names)} numbers, one per "
                                   f"proto symbol {self.names}: {error}") from None
        if c.shape != (len(self.names),):
            raise InstructionError(f"need {len(self.names)} coefficients, one per proto symbol "
                                   f"{self.names}; got {c.tolist()}")
        return self.family.parameters(c[None])[0]

    def _predict(self, t):
        return self.effect.predict_parameters(np.atleast_2d(t)).reshape(-1, len(self.outputs))

    def instruct(self, text, coefficients) -> Step:
        """Carry out ``text`` from the mixture ``coefficients`` ``(m,)`` (module docstring)."""
        instruction = parse(text)
        t = self._check(coefficients)
        before = self.family.coefficients(t[None])[0]
        predicted_before = self._predict(t)[0]
        toward = {}
        for effect_name, sign in instruction.moves.items():
            if (effect_name, sign) not in self.targets:
                raise InstructionError(
                    f"{text!r}: no proto symbol here is labelled for a {effect_name} change; "
                    f"this space understands {self.supported_words()}")
            name = self.targets[effect_name, sign]
            t = self._move(text, t, name, effect_name, sign, instruction.step)
            toward[effect_name] = name
        after = self.family.coefficients(t[None])[0]
        self._check_feasible(text, after)
        predicted_after = self.effect.predict(after[None]).reshape(len(self.outputs))
        return Step(instruction, before, after, predicted_before, predicted_after, toward)

    def _move(self, text, t, name, effect_name, sign, step):
        """Family parameters after moving toward ``name`` until ``effect_name`` changed by step."""
        vertex = self.family.vertices[self.names.index(name)]
        direction = vertex - t
        length = float(np.linalg.norm(direction))
        opposite = self.targets.get((effect_name, -sign))
        axis = (None if opposite is None else
                vertex - self.family.vertices[self.names.index(opposite)])
        # At the proto symbol, or past it as seen from the opposite one: carry on along the
        # line from the opposite one through it (moving to the vertex would go back).
        if axis is not None and direction @ axis <= 1e-9 * np.linalg.norm(axis):
            axis = axis / np.linalg.norm(axis)
            past = float(-(direction @ axis))
            if past >= EXTRAPOLATION_LIMIT:
                raise InstructionError(
                    f"{text!r}: already {past:.3g} past {name!r} in the family's parameters, "
                    f"the most a move may extrapolate ({EXTRAPOLATION_LIMIT})")
            direction, length = axis, -past
        elif length < 1e-9:
            raise InstructionError(f"{text!r}: already at {name!r} and no proto symbol is "
                                   f"labelled the other way to continue from")
        direction = direction / np.linalg.norm(direction)
        j = self.outputs.index(effect_name)
        reach = length + EXTRAPOLATION_LIMIT

        def gain(s, start=None):
            values = self._predict(t + np.multiply.outer(s, direction))[:, j]
            return sign * (values - (values[0] if start is None else start)) - step, values[0]

        s = np.linspace(0.0, reach, SCAN)  # s[0] = 0: the start's own prediction
        g, start = gain(s)
        crossed = np.flatnonzero(g >= 0)
        if not crossed.size:
            raise InstructionError(
                f"{text!r}: moving toward {name!r} changes the predicted {effect_name} by at "
                f"most {100 * (g.max() + step):+.1f} cm in the asked direction, not the "
                f"{100 * step:.0f} cm asked, within {EXTRAPOLATION_LIMIT} past it")
        k = int(crossed[0])  # >= 1: gain(0) = -step < 0
        fine = np.linspace(s[k - 1], s[k], SCAN)  # the crossing, to 1/SCAN^2 of the reach
        g = gain(fine, start)[0]
        i = max(int(np.flatnonzero(g >= 0)[0]), 1)
        distance = np.interp(0.0, g[i - 1:i + 1], fine[i - 1:i + 1])
        return t + distance * direction

    def _check_feasible(self, text, coefficients):
        if np.any(coefficients < -1e-12):
            warnings.warn(f"{text!r} gives coefficients {np.round(coefficients, 4).tolist()}: "
                          "extrapolating beyond the demonstrated proto symbols", UserWarning,
                          stacklevel=3)
        if self.durations is not None:
            stay = coefficients @ self.durations
            bad = np.flatnonzero(stay < 1.0)
            if bad.size:
                raise InstructionError(
                    f"{text!r} gives coefficients {np.round(coefficients, 4).tolist()}, whose "
                    f"mixed stay time in state {bad[0]} is {stay[bad[0]]:.3g} frames, below 1 "
                    "(Eq. 8): refused")
