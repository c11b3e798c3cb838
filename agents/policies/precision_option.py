"""The spiking policies' ``precision`` option (``"fp32"``, default, exact; ``"bf16"``, the
spike x weight products in bfloat16, :mod:`..precision`), applied to every spiking network a
policy builds (actor, target actor, spiking critics)."""

from __future__ import annotations

from typing import Any

from ..common import CheckedNetwork
from ..precision import check_precision, effective_precision


class PrecisionOption:
    """Policy mixin: ``precision`` (``"fp32"`` or ``"bf16"``, ValueError otherwise; saved with
    the policy) for every :class:`..common.CheckedNetwork` the policy builds. ``"bf16"`` on a
    device without bfloat16 matrix units warns once, here, and the networks compute in fp32
    (:func:`..precision.effective_precision`)."""

    def __init__(self, *args: Any, precision: str = "fp32", **kwargs: Any):
        who = type(self).__name__
        self.precision = check_precision(precision, who)
        super().__init__(*args, **kwargs)
        resolved = effective_precision(self.precision, self.device, who)
        for module in self.modules():
            if isinstance(module, CheckedNetwork):
                module.precision = resolved

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(precision=self.precision)
        return data
