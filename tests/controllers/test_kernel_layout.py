"""The kernel's named records (``controllers.kernel.layout``): every field written by
``pack``, no two fields overlapping, settings copied by field name, internals columns."""

from __future__ import annotations

import dataclasses
import itertools
import math
from pathlib import Path

import numba
import numpy as np
import pytest

from controllers.config import load_parameter_set
from controllers.kernel import jit, layout
from controllers.kernel.pack import pack, unset_fields
from controllers.settings import LandingConfig, TakeoffConfig
from controllers.spec import cascade_spec
from controllers.vehicle import VehicleParams

DT = 0.001
RECORDS = [layout.PARAMS, layout.CHANNEL_PARAMS, layout.STATE, layout.CHANNEL_STATE]


def _spec(name: str, **options):
    p = VehicleParams()
    return cascade_spec(
        name, params=p, parameter_set=load_parameter_set("tuned"), thrust_min=0.0,
        thrust_max=2.0 * p.hover_thrust, **options,
    )  # fmt: skip


def _worlds():
    pivot = dataclasses.replace(TakeoffConfig(), mode="pivot")
    yield [_spec("rbf-adrc")]
    yield [_spec("pid"), _spec("ladrc"), _spec("ap-adrc")]
    yield [_spec("rbf-adrc", on_ground=True, landing=LandingConfig(start=3.0))]
    yield [dataclasses.replace(_spec("ap-adrc", on_ground=True), takeoff=pivot)]


def _leaves(dtype: np.dtype, base: int = 0):
    """(offset, size, name) of every non-record field of ``dtype``, nested included."""
    for name in dtype.names:
        sub, offset = dtype.fields[name][:2]
        inner = sub.base if sub.subdtype is not None else sub
        if inner.names is not None:
            count = int(np.prod(sub.shape)) if sub.shape else 1
            for k in range(count):
                yield from _leaves(inner, base + offset + k * inner.itemsize)
        else:
            yield base + offset, sub.itemsize, name


@pytest.mark.parametrize("record", RECORDS, ids=lambda r: str(len(r.names)))
def test_no_two_fields_overlap(record: np.dtype) -> None:
    leaves = sorted(_leaves(record))
    for (o1, n1, a), (o2, _, b) in itertools.pairwise(leaves):
        assert o1 + n1 <= o2, f"{a} overlaps {b}"
    assert leaves[-1][0] + leaves[-1][1] <= record.itemsize


def test_the_state_is_float64_only() -> None:
    """The internals read the state as a float row (``layout.state_column``)."""
    for record in (layout.STATE, layout.CHANNEL_STATE):
        assert {d.base for d, *_ in record.fields.values() if d.base.names is None} == {
            np.dtype(np.float64)
        }


@pytest.mark.parametrize("specs", list(_worlds()), ids=["rbf", "mixed", "landing", "pivot"])
def test_pack_writes_every_field(specs) -> None:
    packed = pack(specs, DT)  # pack fills with NaN and refuses to return a field unset
    assert unset_fields(packed.params) == []
    assert not np.isnan(packed.P).any()


def test_a_field_left_unset_is_named() -> None:
    packed = pack([_spec("ladrc")], DT)
    packed.params[0].takeoff.pivot_hold = np.nan
    packed.params[0].ch[4].zoh = np.array(np.nan).view(np.int64)
    assert unset_fields(packed.params) == ["takeoff.pivot_hold", "ch.zoh"]


def _float_fields(cls: type) -> set[str]:
    return {f.name for f in dataclasses.fields(cls) if isinstance(f.default, float | tuple)}


def test_settings_are_copied_by_field_name() -> None:
    takeoff = dataclasses.replace(TakeoffConfig(), mode="pivot", pivot_hold=0.61)
    landing = LandingConfig(start=3.0, wait_max=7.5)
    spec = dataclasses.replace(_spec("rbf-adrc", landing=landing), takeoff=takeoff)
    p = pack([spec], DT).params[0]
    assert set(p.takeoff.dtype.names) == _float_fields(TakeoffConfig)
    assert set(p.landing.dtype.names) == _float_fields(LandingConfig)
    assert p.takeoff.pivot_hold == 0.61 and p.landing.wait_max == 7.5
    assert tuple(p.takeoff.foot) == takeoff.foot
    for c, ch in enumerate(spec.channels):
        for name in p.ch[c].adrc.dtype.names:
            assert p.ch[c].adrc[name] == getattr(ch.gains, name)
    roll = spec.channels[3]
    assert p.ch[3].network.weight_bound == roll.network.weight_bound
    assert p.ch[3].net_inv_scale[1] == 1.0 / roll.network.input_scale[1]
    assert p.tan_tilt == math.tan(spec.max_tilt)
    np.testing.assert_allclose(p.mixer @ p.allocation, np.eye(4), atol=1e-12)


def test_internals_columns_name_their_fields() -> None:
    specs = [_spec("pid"), _spec("rbf-adrc")]
    packed = pack(specs, DT)
    names = packed.internal_names
    for w, spec in enumerate(specs):
        for k, name in enumerate(names):
            column = packed.F[w, k]
            if name in layout.OWN_SIGNALS:
                assert column == layout.state_column(name)
                continue
            channel, signal = name.split(".")
            c = ("x", "y", "z", "roll", "pitch", "yaw").index(channel)
            if signal not in spec.channels[c].internal_names:
                assert column == -1
                continue
            signals = layout.PID_SIGNALS if spec.channels[c].is_pid else layout.ADRC_SIGNALS
            assert column == layout.state_column(signals[signal], c)
    assert layout.state_column("phase") == 0


def test_the_kernel_cache_is_keyed_on_the_records() -> None:
    """A settings field added outside the kernel's files changes the records, and with
    them the cache folder (a stale kernel would read the old offsets)."""
    assert "pivot_hold" in layout.RECORDS_KEY and "wait_max" in layout.RECORDS_KEY
    sources = sorted(Path(jit.__file__).parent.glob("*.py"))
    salt = numba.__version__ + layout.RECORDS_KEY
    assert jit.source_cache(Path(jit.__file__).parent, "kernel", sources, salt) == jit.CACHE_DIR
