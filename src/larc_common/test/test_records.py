"""slot_init: the same records as the dataclass __init__ builds, still frozen."""

import dataclasses
import pickle

from larc_common.records import slot_init
from larc_common.state import VehicleState
import pytest


@dataclasses.dataclass(frozen=True, slots=True)
class Plain:
    t: float
    position: tuple[float, float, float]
    label: str


@slot_init
@dataclasses.dataclass(frozen=True, slots=True)
class Fast:
    t: float
    position: tuple[float, float, float]
    label: str


def _values(record: object) -> tuple[object, ...]:
    return tuple(getattr(record, f.name) for f in dataclasses.fields(record))  # type: ignore


def test_slot_init_replaces_the_generated_init() -> None:
    assert Fast.__init__ is not Plain.__init__
    assert Fast.__init__.__qualname__ == 'Fast.__init__'


@pytest.mark.parametrize('args, kwargs', [
    ((1.5, (1.0, 2.0, 3.0), 'a'), {}),
    ((1.5,), {'label': 'a', 'position': (1.0, 2.0, 3.0)}),
    ((), {'t': -0.0, 'position': (float('nan'),) * 3, 'label': ''}),
])
def test_the_fields_are_what_the_dataclass_init_stores(args, kwargs) -> None:
    fast, plain = Fast(*args, **kwargs), Plain(*args, **kwargs)
    assert [repr(v) for v in _values(fast)] == [repr(v) for v in _values(plain)]
    assert all(a is b for a, b in zip(_values(fast), _values(plain), strict=True))


def test_the_record_stays_a_frozen_dataclass() -> None:
    record = Fast(1.0, (0.0, 0.0, 0.0), 'x')
    with pytest.raises(dataclasses.FrozenInstanceError):
        record.t = 2.0  # type: ignore[misc]
    assert record == Fast(t=1.0, position=(0.0, 0.0, 0.0), label='x')
    assert hash(record) == hash(Fast(1.0, (0.0, 0.0, 0.0), 'x'))
    assert dataclasses.replace(record, t=3.0) == Fast(3.0, (0.0, 0.0, 0.0), 'x')
    assert pickle.loads(pickle.dumps(record)) == record
    assert repr(record) == "Fast(t=1.0, position=(0.0, 0.0, 0.0), label='x')"
    assert not hasattr(record, '__dict__')


def test_arguments_are_checked_as_by_any_function() -> None:
    with pytest.raises(TypeError, match='label'):
        Fast(1.0, (0.0, 0.0, 0.0))  # type: ignore[call-arg]
    with pytest.raises(TypeError, match='unexpected keyword'):
        Fast(1.0, (0.0, 0.0, 0.0), 'x', extra=1)  # type: ignore[call-arg]
    with pytest.raises(TypeError, match='multiple values'):
        Fast(1.0, (0.0, 0.0, 0.0), 'x', t=2.0)  # type: ignore[misc]


def test_the_stack_records_use_it() -> None:
    assert VehicleState(0.5, (0.0,) * 5, (1.0,) * 5).nu == (1.0,) * 5
    assert 'Store the fields' in (VehicleState.__init__.__doc__ or '')


def _refused(cls: type) -> None:
    with pytest.raises(TypeError, match='slot_init'):
        slot_init(cls)


def test_what_it_cannot_do_is_refused() -> None:
    class NotDataclass:
        pass

    @dataclasses.dataclass(slots=True)
    class NotFrozen:
        t: float

    @dataclasses.dataclass(frozen=True)
    class NoSlots:
        t: float

    @dataclasses.dataclass(frozen=True, slots=True)
    class WithDefault:
        t: float = 0.0

    @dataclasses.dataclass(frozen=True, slots=True)
    class WithPostInit:
        t: float

        def __post_init__(self) -> None:
            pass

    @dataclasses.dataclass(frozen=True, slots=True)
    class NamedSelf:
        self: float

    for cls in (NotDataclass, NotFrozen, NoSlots, WithDefault, WithPostInit, NamedSelf):
        _refused(cls)
