"""Named errors (fsmm_gym.errors): every class survives pickling, as worker processes need."""

from __future__ import annotations

import inspect
import pickle

import pytest

from fsmm_gym import errors

ERROR_CLASSES = [cls for _, cls in inspect.getmembers(errors, inspect.isclass)
                 if issubclass(cls, BaseException) and cls.__module__ == errors.__name__]


def _example(cls: type[BaseException]) -> BaseException:
    """An instance of ``cls`` with a distinct value for every ``__init__`` parameter it declares."""
    params = [p for p in inspect.signature(cls.__init__).parameters.values()
              if p.name != "self" and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    if not params:
        return cls(f"{cls.__name__} message")
    return cls(**{p.name: f"{p.name} of {cls.__name__}" for p in params})


def test_every_error_class_is_discovered():
    names = {cls.__name__ for cls in ERROR_CLASSES}
    assert {"FSMMError", "InvalidParameterError", "UnknownParameterError", "ConfigFileError"} <= names
    assert all(issubclass(cls, errors.FSMMError) for cls in ERROR_CLASSES)


@pytest.mark.parametrize("cls", ERROR_CLASSES, ids=lambda c: c.__name__)
def test_error_round_trips_through_pickle(cls):
    err = _example(cls)
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is cls
    assert str(back) == str(err) and back.args == err.args
    assert vars(back) == vars(err)
