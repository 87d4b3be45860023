"""
The member's perception plug-in: what turns a camera frame into a :class:`Classification`.

A classifier is any object with ``classify(rgb) -> Classification`` (:class:`Classifier`).
The member's ``classifier`` parameter chooses it: a built-in name (``hrl_search_opencv``,
:mod:`member_node.classifier`) or an entry-point string ``package.module:Name``, where
``Name`` is a class (made with no arguments) or an object with a ``classify`` method, so a
user can put their own detector there without changing this package. The classifier's
confidence must mean something: below the member's ``min_confidence`` a frame is not
acted on.
"""

from __future__ import annotations

import importlib
from typing import Protocol

from member_node import classifier as opencv
from member_node.classifier import Classification
import numpy as np
from numpy.typing import NDArray

DEFAULT = 'hrl_search_opencv'


class Classifier(Protocol):
    """Turns one RGB frame into a block status, survivor seen, confidence and quality."""

    def classify(self, rgb: NDArray[np.uint8]) -> Classification:
        """
        Classify one frame.

        :param rgb: image, shape (H, W, 3), RGB, uint8.
        :raises ValueError: for an image it cannot classify (the member drops the frame).
        """
        ...


class OpenCvClassifier:
    """The built-in colour-and-structure classifier (:mod:`member_node.classifier`)."""

    def classify(self, rgb: NDArray[np.uint8]) -> Classification:
        """Classify one frame with :func:`member_node.classifier.classify`."""
        return opencv.classify(rgb)


BUILT_IN: dict[str, type] = {DEFAULT: OpenCvClassifier}


class ClassifierError(ValueError):
    """The ``classifier`` parameter names nothing usable; the message says why."""


def load_classifier(spec: str) -> Classifier:
    """
    Return the classifier ``spec`` names: a built-in name or ``module:Name``.

    :raises ClassifierError: if the module or name is missing or has no ``classify``.
    """
    if spec in BUILT_IN:
        return BUILT_IN[spec]()
    module_name, _, attribute = spec.partition(':')
    if not module_name or not attribute:
        raise ClassifierError(f'{spec!r} is neither a built-in classifier '
                              f'({", ".join(BUILT_IN)}) nor a module:Name entry point')
    try:
        target = getattr(importlib.import_module(module_name), attribute)
    except (ImportError, AttributeError) as error:
        raise ClassifierError(f'cannot load {spec!r}: {error}') from None
    instance = target() if isinstance(target, type) else target
    if not callable(getattr(instance, 'classify', None)):
        raise ClassifierError(f'{spec!r} has no classify(rgb) method')
    return instance


def check_classification(result: object) -> Classification:
    """
    Return a plug-in's result if it is a usable Classification.

    :raises ValueError: naming what is wrong (the member drops the frame and counts it).
    """
    if not isinstance(result, Classification):
        raise ValueError(f'the classifier returned {type(result).__name__}, not a '
                         'Classification')
    for name in ('confidence', 'quality'):
        value = getattr(result, name)
        if not 0.0 <= value <= 1.0:  # NaN fails too
            raise ValueError(f'the classifier returned {name} {value}, not in [0, 1]')
    return result
