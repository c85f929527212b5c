"""A tug's report (tugdp_tug.tug.Report) to and from tugdp_msgs/TugReport."""
from __future__ import annotations

from typing import Any

from tugdp_core import graph
from tugdp_msgs.msg import TugReport
from tugdp_ros.convert import header
from tugdp_tug.tug import Report


def report_msg(t_ns: int, tug: int, r: Report) -> TugReport:
    """Tug `tug`'s report of step k = r.k, stamped t_k (ns), in base_link_frd."""
    return TugReport(header=header(t_ns, graph.FRAME_BODY), tug=tug, state=r.state, force=float(r.force),
                     command_received=bool(r.received), available=bool(r.available), f_max=float(r.f_max))


def report_of(k: int, msg: Any) -> Report:
    """The report of step k that a TugReport carries (admitted: tugdp_ros.rules.tug_report)."""
    return Report(k=k, state=int(msg.state), force=float(msg.force), received=bool(msg.command_received),
                  available=bool(msg.available), f_max=float(msg.f_max))
