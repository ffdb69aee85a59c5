"""
Frozen records that are cheap to build: the values the cores hand each other every step.

The ``__init__`` that ``dataclass(frozen=True)`` writes stores each field through
``object.__setattr__``, since the class's own ``__setattr__`` refuses (that is what frozen
means); in CPython that costs about 100 ns a field, and one control step of the embedded
runner builds some 65 fields of such records (reference samples, odometry states, guidance
and control outputs). :func:`slot_init` gives a frozen, slotted dataclass an ``__init__``
with the same parameters that stores through the slots' descriptors instead, about half the
cost (``benchmarks/bench_step.py``). The class stays frozen, and everything else dataclasses
wrote (``__eq__``, ``__repr__``, ``__hash__``, ``__match_args__``, ``fields``, ``replace``)
is untouched.
"""

from __future__ import annotations

import dataclasses
from typing import Any, TypeVar

__all__ = ['slot_init']

_T = TypeVar('_T')


def slot_init(cls: type[_T]) -> type[_T]:
    """
    Replace the ``__init__`` of a frozen, slotted dataclass by one that stores its slots.

    Apply it over ``@dataclass(frozen=True, slots=True)``. The new ``__init__`` takes the
    same parameters, positional or by keyword, and stores them unchanged.

    Raises
    ------
    TypeError
        If ``cls`` is not a frozen, slotted dataclass, or has what this ``__init__`` does
        not do: a ``__post_init__``, defaults, keyword-only or ``init=False`` fields.

    """
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f'slot_init needs a dataclass, got {cls!r}')
    params: Any = cls.__dataclass_params__  # type: ignore[attr-defined]
    if not params.frozen or '__slots__' not in cls.__dict__:
        raise TypeError(f'slot_init needs @dataclass(frozen=True, slots=True) on {cls!r}')
    if hasattr(cls, '__post_init__'):
        raise TypeError(f'slot_init does not call __post_init__; {cls!r} defines one')
    fields = dataclasses.fields(cls)
    for field in fields:
        if (not field.init or field.kw_only is True
                or field.default is not dataclasses.MISSING
                or field.default_factory is not dataclasses.MISSING):
            raise TypeError(f'slot_init needs plain fields without defaults; {cls!r} field '
                            f'{field.name!r} is not one')
    names = [field.name for field in fields]
    setters = [f'_set_{k}' for k in range(len(names))]
    if 'self' in names or set(names) & set(setters):
        raise TypeError(f'slot_init cannot name its parameters: {cls!r} has fields {names}')
    # Generated as dataclasses does: one assignment per field, no loop to pay for.
    body = ''.join(f'        {setter}(self, {name})\n'
                   for setter, name in zip(setters, names, strict=True)) or '        pass\n'
    setter_list, name_list = ', '.join(setters), ', '.join(names)
    source = (f'def make({setter_list}):\n'
              f'    def __init__(self, {name_list}):\n{body}'
              '    return __init__\n')
    namespace: dict[str, Any] = {}
    exec(source, {}, namespace)  # our own text, built from the field names
    init = namespace['make'](*(cls.__dict__[name].__set__ for name in names))
    init.__qualname__ = f'{cls.__qualname__}.__init__'
    init.__module__ = cls.__module__
    init.__doc__ = f'Store the fields of {cls.__name__} ({name_list}).'
    cls.__init__ = init  # type: ignore[method-assign]
    return cls
