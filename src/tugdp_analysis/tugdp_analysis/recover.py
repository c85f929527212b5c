"""`recover BAG [--out FOLDER]`: a complete bag from one that was never finished.

A recorder killed, a disk that filled or a copy cut short leaves an MCAP without its summary
and footer (and, before tugdp wrote metadata.yaml at the start, without metadata.yaml). This
keeps every message of every complete chunk (tugdp_sim.bagscan: framing checked, chunks
decompressed, CRCs matched), in file order with their channels, schemas, sequence numbers and
attachments, and writes a finished, indexed MCAP with a true metadata.yaml (custom_data
`tugdp.bag_state: recovered`). In place, the unfinished file is kept beside it as
`<name>.mcap.unfinished` (nothing is deleted). It says how many messages it kept, the steps
of each topic it kept, and what is missing after them. The same job as `mcap recover` and
`ros2 bag reindex` together, with no tool beyond this package.
"""
from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from mcap.writer import Writer

from tugdp_core import build as core_build
from tugdp_core import graph, scenario
from tugdp_sim import bag, bagscan


@dataclass
class TopicKept:
    topic: str
    messages: int = 0
    steps: list[int] = field(default_factory=list)  # grid steps of its messages, sorted, unique

    def stride(self) -> int | None:
        """Steps between two messages of a periodic topic (1: every step; 5: the 2 Hz scene),
        or None for one that is not (a few messages at the start or the end)."""
        gaps = [b - a for a, b in zip(self.steps, self.steps[1:], strict=False)]
        if len(gaps) < 2:
            return None
        common = max(set(gaps), key=gaps.count)
        return common if gaps.count(common) >= 0.9 * len(gaps) else None

    def ranges(self) -> str:
        """The kept steps as ranges of the topic's own period, e.g. '0-2377', '0-99, 120-130'
        or '0-2375 (every 5)'."""
        every = self.stride() or 1
        runs: list[list[int]] = []  # [first, last] of each unbroken run
        for k in self.steps:
            if runs and runs[-1][1] == k - every:
                runs[-1][1] = k
            else:
                runs.append([k, k])
        text = ', '.join(str(a) if a == b else f'{a}-{b}' for a, b in runs) or 'none'
        return text + (f' (every {every})' if every > 1 else '')

    def missing_after(self, last_step: int) -> str:
        """The steps of a periodic topic the run had after its last kept one ('' if none)."""
        every = self.stride()
        if every is None or not self.steps or self.steps[-1] + every > last_step:
            return ''
        return f'{self.steps[-1] + every}-{last_step}' + (f' (every {every})' if every > 1 else '')


@dataclass
class Recovery:
    source: Path
    condition: bagscan.Condition
    out: Path | None  # the bag folder written (None: nothing to do, or nothing to keep)
    kept: int  # messages kept
    topics: dict[str, TopicKept]
    expected_steps: int | None  # the run's last step, from its stored scenario
    note: str = ''

    def lines(self) -> list[str]:
        c = self.condition
        if c.finished and self.out is None:
            return [f'recover: {c.path} is finished; {self.note or "nothing to do"}']
        head = [f'recover: {c.path}: ' + ('finished' if c.finished else f'not finished ({c.cut})')]
        if not self.kept:
            return [*head, 'recover: no complete chunk: not one message can be kept; nothing written']
        t_end = '' if c.t_end_ns is None else f', up to t = {c.t_end_ns * 1e-9:.1f} s'
        cut = ''
        if c.cut_chunk_ns is not None:
            cut = f' (a chunk of t = {c.cut_chunk_ns[0] * 1e-9:.1f}-{c.cut_chunk_ns[1] * 1e-9:.1f} s)'
        head.append(f'recover: kept {self.kept} messages of {len(self.topics)} topics in {c.chunks} complete '
                    f'chunks{t_end}; lost the last {c.lost_bytes} bytes{cut}')
        last = f'steps to {self.expected_steps}' if self.expected_steps is not None else 'steps'
        rows = [f'  {"topic":32s} {"messages":>9s}  steps kept / missing after them (the run had {last})']
        for t in sorted(self.topics.values(), key=lambda t: t.topic):
            missing = t.missing_after(self.expected_steps) if self.expected_steps is not None else ''
            after = f' / {missing}' if missing else ''
            rows.append(f'  {t.topic:32s} {t.messages:9d}  {t.ranges()}{after}')
        return [*head, *rows, f'recover: wrote {self.out}'
                + (f' (the unfinished file kept as {c.path.name}.unfinished)' if self.out == c.path.parent else '')]

    def as_dict(self) -> dict[str, Any]:
        c = self.condition
        return {'source': str(self.source), 'finished': c.finished, 'cut': c.cut, 'kept_messages': self.kept,
                'chunks': c.chunks, 'lost_bytes': c.lost_bytes,
                't_end_s': None if c.t_end_ns is None else c.t_end_ns * 1e-9,
                'expected_last_step': self.expected_steps, 'out': str(self.out) if self.out else None,
                'topics': {t.topic: {'messages': t.messages, 'steps': t.ranges()} for t in self.topics.values()}}


def _custom_data(folder: Path) -> dict[str, str]:
    meta = folder / 'metadata.yaml'
    try:
        info = (yaml.safe_load(meta.read_text()) or {}).get('rosbag2_bagfile_information', {})
    except (OSError, yaml.YAMLError, AttributeError):
        return {}
    return {str(k): str(v) for k, v in (info.get('custom_data') or {}).items()}


def _expected_last_step(got: bagscan.Salvage, path: Path) -> tuple[int | None, int | None]:
    """(last step, control period in ns) of the run, from the stored scenario (None if absent)."""
    for a in got.attachments:
        if a.name == bag.SCENARIO_ATTACHMENT:
            try:
                sc = scenario.load_text(bytes(a.data).decode(), path / bag.SCENARIO_ATTACHMENT)
            except scenario.ScenarioError:
                return None, None
            return core_build.steps(sc), graph.period_ns(float(sc['run.control_period_s']))
    return None, None


def recover(bag_dir: Path, out: Path | None = None) -> Recovery:
    """Recover the bag at `bag_dir` (a folder, or its .mcap) into `out` (a new folder; None: in
    place). BagError naming the file if it cannot be read or written."""
    path = bag.mcap_file(bag_dir)
    folder = path.parent
    try:
        got = bagscan.salvage(path)
    except OSError as exc:
        raise bag.BagError(f'{path}: cannot read ({exc.strerror})') from None
    cond = got.condition
    custom = _custom_data(folder)
    last_step, h_ns = _expected_last_step(got, folder)
    topics: dict[str, TopicKept] = {}
    for m in got.messages:
        ch = got.channels.get(m.channel_id)
        if ch is None:
            continue
        t = topics.setdefault(ch.topic, TopicKept(ch.topic))
        t.messages += 1
        if h_ns and m.log_time % h_ns == 0:
            t.steps.append(m.log_time // h_ns)
    for t in topics.values():
        t.steps = sorted(set(t.steps))
    kept = sum(t.messages for t in topics.values())
    result = Recovery(path, cond, None, kept, topics, last_step)
    if cond.finished and out is None:
        if custom.get(bag.BAG_STATE) == 'recording' or not (folder / 'metadata.yaml').is_file():
            result.note = 'its metadata.yaml was not'
        else:
            return result
    if not kept:
        return result
    target = out if out is not None else folder
    if out is not None:
        if out.exists() and any(out.iterdir()):
            raise bag.BagError(f'{out}: exists and is not empty')
        out.mkdir(parents=True, exist_ok=True)
    name = f'{target.name}_0.mcap' if out is not None else path.name
    tmp = target / f'{name}.recovering'
    meta = _metadata(got, custom, name)
    try:
        _write(tmp, got, meta)
        if out is None:
            path.replace(folder / f'{path.name}.unfinished')
        tmp.replace(target / name)
        bag.metadata_yaml(target, meta)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise bag.BagError(f'{target}: cannot write the recovered bag ({exc.strerror})') from None
    result.out = target
    return result


def _bag_topics(got: bagscan.Salvage) -> list[bag.Topic]:
    out = []
    for ch in got.channels.values():
        schema = got.schemas.get(ch.schema_id)
        try:
            qos = yaml.safe_load(ch.metadata.get('offered_qos_profiles', '')) or []
        except yaml.YAMLError:
            qos = []
        out.append(bag.Topic(ch.topic, schema.name if schema else '', qos if isinstance(qos, list) else [],
                             ch.metadata.get('topic_type_hash')))
    return out


def _metadata(got: bagscan.Salvage, custom: dict[str, str], name: str) -> dict[str, Any]:
    counts: dict[str, int] = {}
    for m in got.messages:
        ch = got.channels.get(m.channel_id)
        if ch is not None:
            counts[ch.topic] = counts.get(ch.topic, 0) + 1
    times = [m.log_time for m in got.messages]
    return bag.bag_information([name], _bag_topics(got), counts, min(times) if times else None,
                               max(times) if times else 0, {**custom, bag.BAG_STATE: 'recovered'})


def _write(tmp: Path, got: bagscan.Salvage, meta: dict[str, Any]) -> None:
    with tmp.open('wb') as f:
        w = Writer(f)
        w.start(profile='ros2', library='tugdp recover')
        schema_ids = {old: w.register_schema(s.name, s.encoding, s.data) for old, s in sorted(got.schemas.items())}
        channel_ids = {old: w.register_channel(c.topic, c.message_encoding, schema_ids.get(c.schema_id, 0),
                                               dict(c.metadata)) for old, c in sorted(got.channels.items())}
        for a in got.attachments:
            w.add_attachment(a.create_time, a.log_time, a.name, a.media_type, a.data)
        for m in got.messages:
            if m.channel_id in channel_ids:
                w.add_message(channel_ids[m.channel_id], m.log_time, m.data, m.publish_time, m.sequence)
        for md in got.metadata:
            if md.name != 'rosbag2':  # rebuilt below from what was kept
                w.add_metadata(md.name, dict(md.metadata))
        w.add_metadata('rosbag2', {'serialized_metadata': yaml.safe_dump(meta['rosbag2_bagfile_information'],
                                                                         sort_keys=False)})
        w.finish()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='recover', description=__doc__.split('\n\n')[0])
    ap.add_argument('bag', type=Path, help='a bag folder (or its .mcap file)')
    ap.add_argument('--out', type=Path, help='write the recovered bag to this new folder (default: in place, the '
                                             'unfinished file kept beside it)')
    args = ap.parse_args(argv)
    try:
        result = recover(args.bag, args.out)
    except bag.BagError as exc:
        print(f'recover: {exc}', file=sys.stderr)
        return 2
    print('\n'.join(result.lines()))
    return 0 if result.out is not None or result.condition.finished else 1


if __name__ == '__main__':
    sys.exit(main())
