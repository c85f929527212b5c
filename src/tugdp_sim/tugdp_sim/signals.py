"""The recorded signals, one table: each signal of a run's series (first axis: step k), the
topic and message field the node system carries it in, its width and its value when a step
has no message. The in-process loop records exactly these names; a bag is read back into
them (tugdp_analysis.bagseries); the in-process bag is written from them with the nodes' own
message builders.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from tugdp_core import graph


@dataclass(frozen=True)
class Signal:
    topic: str  # graph topic that carries it; '' = in-process only (no message has it)
    field: str  # message field of that topic
    width: int  # values per step (0 = a scalar; PER_TUG = one per tug, the scenario's tug count)
    missing: Any  # value of a step without a message

    def values(self, n_tugs: int) -> int:
        """Values per step in a run with n_tugs tugs (0 = a scalar)."""
        return n_tugs if self.width == PER_TUG else self.width


NAN = math.nan
PER_TUG = -1  # Signal.width of a per-tug list

SIGNALS: dict[str, Signal] = {
    # truth (ship/state): eta with its unwrapped heading (field psi_unwrapped)
    'eta': Signal(graph.SHIP_STATE, 'eta', 3, NAN),
    'nu': Signal(graph.SHIP_STATE, 'nu', 3, NAN),
    'b': Signal(graph.SHIP_STATE, 'b', 3, NAN),
    'xi': Signal(graph.SHIP_STATE, 'xi', 6, NAN),
    'eta_w': Signal(graph.SHIP_STATE, 'eta_w', 3, NAN),
    # sensors
    'y': Signal(graph.MEASUREMENT, 'y', 3, NAN),
    'position_valid': Signal(graph.MEASUREMENT, 'position_valid', 0, False),
    'heading_valid': Signal(graph.MEASUREMENT, 'heading_valid', 0, False),
    # observer
    'eta_hat': Signal(graph.OBSERVER_STATE, 'eta_hat', 3, NAN),
    'nu_hat': Signal(graph.OBSERVER_STATE, 'nu_hat', 3, NAN),
    'b_hat': Signal(graph.OBSERVER_STATE, 'b_hat', 3, NAN),
    'xi_hat': Signal(graph.OBSERVER_STATE, 'xi_hat', 6, NAN),
    'innovation': Signal(graph.OBSERVER_STATE, 'innovation', 3, NAN),
    'measurement_used': Signal(graph.OBSERVER_STATE, 'measurement_used', 0, False),
    'position_rejected': Signal(graph.OBSERVER_STATE, 'position_rejected', 0, False),
    'rejected_total': Signal(graph.OBSERVER_STATE, 'rejected_total', 0, 0),
    'since_fix_s': Signal(graph.OBSERVER_STATE, 'since_position_fix_s', 0, NAN),
    'omega_hat': Signal(graph.OBSERVER_STATE, 'omega_hat', 3, NAN),
    # guidance
    'eta_d': Signal(graph.REFERENCE, 'eta_d', 3, NAN),
    'eta_d_dot': Signal(graph.REFERENCE, 'eta_d_dot', 3, NAN),
    'eta_d_ddot': Signal(graph.REFERENCE, 'eta_d_ddot', 3, NAN),
    # SMC: tau_c as force.x, force.y, torque.z of the wrench; s only in-process
    'tau_c': Signal(graph.WRENCH, 'wrench', 3, NAN),
    's': Signal('', '', 3, NAN),
    # allocation
    'tau_achieved': Signal(graph.ALLOCATION_STATUS, 'tau_achieved', 3, NAN),
    'residual': Signal(graph.ALLOCATION_STATUS, 'residual', 3, NAN),
    'status': Signal(graph.ALLOCATION_STATUS, 'status', 0, -1),
    'status_text': Signal(graph.ALLOCATION_STATUS, 'status_text', 0, ''),
    'iterations': Signal(graph.ALLOCATION_STATUS, 'iterations', 0, 0),
    'saturated_low': Signal(graph.ALLOCATION_STATUS, 'saturated_low', PER_TUG, False),
    'saturated_high': Signal(graph.ALLOCATION_STATUS, 'saturated_high', PER_TUG, False),
    'unreachable': Signal(graph.ALLOCATION_STATUS, 'unreachable', 6, False),
    'f': Signal(graph.TUG_COMMAND, 'force', PER_TUG, NAN),
    # consequence analysis (dp/consequence, a DiagnosticArray: its level and values,
    # tugdp_ros.codecs.consequence_of)
    'consequence_level': Signal(graph.CONSEQUENCE, 'level', 0, -1),
    'consequence_margin': Signal(graph.CONSEQUENCE, 'margin', 0, NAN),
    'consequence_intact_margin': Signal(graph.CONSEQUENCE, 'intact_margin', 0, NAN),
    'consequence_loss_margin': Signal(graph.CONSEQUENCE, 'margin_without_tug_i', PER_TUG, NAN),
    'consequence_load': Signal(graph.CONSEQUENCE, 'load', 3, NAN),
    # the tugs as the plant reports them: at step k, the mean force delivered over [t_k-1, t_k]
    'available': Signal(graph.TUG_STATUS, 'available', PER_TUG, True),
    'force_delivered': Signal(graph.TUG_STATUS, 'force_delivered', PER_TUG, NAN),
    'tau_delivered': Signal(graph.TUG_STATUS, 'tau_delivered', 3, NAN),
    'tug_state': Signal(graph.TUG_STATUS, 'state', PER_TUG, -1),  # tugdp_tug.tug.PUSHING .. OFF
    'command_received': Signal(graph.TUG_STATUS, 'command_received', PER_TUG, False),
    'lost': Signal(graph.TUG_STATUS, 'lost', PER_TUG, False),
}
# numpy dtype of the series whose values are not floats or bools
DTYPES: dict[str, Any] = {'status': int, 'iterations': int, 'rejected_total': int, 'status_text': object,
                          'consequence_level': int, 'tug_state': int}
