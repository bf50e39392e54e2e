"""What carries a lifted box: the palms' grip against the box's weight in the final hold.

The success test (:func:`robot.grasp.judge`) asks that both hand links touch the box
from the grip to the end; it does not ask how hard. A box could, in principle, rest
on the forearms while the palms merely touch it, and pass. :func:`support` measures
that from a recorded trial (no new simulation); it judges nothing. Over the final
``min_hold`` seconds (the samples the success test's lift is judged on):

- the friction the palms' squeeze can hold, mu (N_left + N_right), against the box's
  weight m g. The box's sliding friction mu governs all its contacts (its geom has
  contact priority, :mod:`robot.scene`) and MuJoCo's friction cone bounds each contact's
  tangential force by mu times its normal force, so a ratio of at least 1 in every
  sample says the palms alone could hold the box up;
- the normal force of the forearms, upper arms and body on the box, against its weight:
  what a box resting on the arms would show.
"""

from __future__ import annotations

from dataclasses import dataclass

from robot.checks import check_number
from robot.grasp import TrialFeatures, TrialRecord, as_features, final_hold

#: m / s^2: MuJoCo's default gravity, which :mod:`robot.scene` keeps.
GRAVITY = 9.81
_CARRIERS = ("left arm", "right arm", "body")


@dataclass(frozen=True)
class Support:
    """What held the box in the final hold of one trial (nan: no sample in the hold).

    ``palm_capacity`` is the smallest, over the hold's samples, of mu (N_left +
    N_right) / (m g); ``arm_force`` the largest of the arms' and body's normal force
    on the box / (m g); ``arm_contact`` the fraction of the hold's samples in which
    an arm or the body touched the box; ``samples`` how many samples the hold has.
    """

    palm_capacity: float
    arm_force: float
    arm_contact: float
    samples: int


def support(record: TrialRecord | TrialFeatures, min_hold: float) -> Support:
    """The :class:`Support` of ``record`` over its final ``min_hold`` seconds.

    The hold is :func:`robot.grasp.final_hold`, the samples the success test judges the
    lift on; none if the trial stopped early. ``min_hold`` seconds must be positive.
    """
    record = as_features(record)
    check_number("min_hold", min_hold, above=0, scalar_arrays=True)
    final = final_hold(record, min_hold)
    if not final.any():
        nan = float("nan")
        return Support(nan, nan, nan, 0)
    weight = record.box.mass * GRAVITY
    palms = record.pair("box", "left hand") + record.pair("box", "right hand")
    carriers = sum(record.pair("box", c) for c in _CARRIERS)
    return Support(
        palm_capacity=float((record.box.friction * palms[final]).min() / weight),
        arm_force=float(carriers[final].max() / weight),
        arm_contact=float((carriers[final] > 0).mean()),
        samples=int(final.sum()),
    )
