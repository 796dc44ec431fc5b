"""The learned model's import starts in the background and is over when a model is made."""

import sys

import planner.refinement.effect_models as effect_models


def test_the_prefetch_has_ended_when_the_learned_model_is_made() -> None:
    effect_models.prefetch_learned_model("auto")
    model = effect_models.effect_model("learned")
    assert effect_models._prefetch is not None and not effect_models._prefetch.is_alive()
    assert "prediction.push.predictor" in sys.modules
    assert model.name == "learned"


def test_simulated_effects_prefetch_nothing(monkeypatch) -> None:
    monkeypatch.setattr(effect_models, "_prefetch", None)
    effect_models.prefetch_learned_model("simulated")
    assert effect_models._prefetch is None
