"""Composition safety: a variant changed from a catalogue one describes itself as changed,
never as its (published) base, in the API, the CLI and the experiment tables."""

import pytest

import acokit
from acokit.catalogue import catalogue
from acokit.errors import ConfigError
from acokit.experiments.spec import ExperimentSpec

PFACO = catalogue().get_variant("pfaco")


def _not_the_paper(v: acokit.Variant) -> None:
    assert v.description != PFACO.description and v.source != PFACO.source
    assert v.description.startswith("pfaco modified: ")
    assert v.source.startswith("composed from pfaco (") and PFACO.source in v.source


def test_each_change_is_named_in_the_description_and_the_source_names_the_base():
    v = PFACO.with_plugin("epsilon-greedy").without("ltos").with_params({"rho": 0.3})
    _not_the_paper(v)
    assert v.description == "pfaco modified: + epsilon-greedy; - ltos; rho=0.3"
    assert v.base is PFACO and v.changes == ("+ epsilon-greedy", "- ltos", "rho=0.3")
    assert v.registry is catalogue()  # the registry that made it travels on


@pytest.mark.parametrize("change", [
    lambda v: v.without("ltos"),
    lambda v: v.with_plugin(("ltos", {"depth": 1})),
    lambda v: v.with_params({"ltos.depth": 1}),
])  # fmt: skip
def test_every_kind_of_change_relabels(change):
    _not_the_paper(change(PFACO))


def test_no_change_keeps_the_base_label():
    assert PFACO.with_params({}) is PFACO
    copy = acokit.Variant.from_mapping({"base": "pfaco", "name": "mine"})
    assert copy.description == PFACO.description and copy.source == PFACO.source


def test_toml_base_add_remove_params_relabels(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('base = "pfaco"\nremove = ["ltos"]\nadd = ["inverse-length"]\n'
                    "[params]\nrho = 0.3\n")  # fmt: skip
    v = acokit.Variant.from_toml(path)
    _not_the_paper(v)
    assert v.description == "pfaco modified: - ltos; + inverse-length; rho=0.3"


def test_a_description_the_user_gives_wins_but_the_source_stays_composed():
    v = acokit.Variant.from_mapping({"base": "pfaco", "remove": ["ltos"], "description": "mine"})
    assert v.description == "mine" and v.source.startswith("composed from pfaco")


def test_approximation_survives_composition_and_comes_with_an_approximate_plugin():
    ncaaco = catalogue().get_variant("ncaaco")
    assert ncaaco.with_params({"rho": 0.3}).approximation
    assert not PFACO.with_plugin("epsilon-greedy").approximation
    assert PFACO.with_plugin("adaptive-q0").approximation  # its source: "approximation of ..."


def _spec(variant):
    return {"variants": [variant], "datasets": ["instance1"], "budgets": ["15-10"]}


def test_an_experiment_refuses_a_changed_variant_under_the_catalogue_name():
    with pytest.raises(ConfigError, match="'pfaco'.*differs from the catalogue's 'pfaco'") as e:
        changed = {"name": "pfaco", "base": "pfaco", "params": {"rho": 0.3}}
        ExperimentSpec.from_mapping(_spec(changed))
    assert "\n" not in str(e.value)
    with pytest.raises(ConfigError, match="'mmas'"):
        ExperimentSpec.from_mapping(_spec({"name": "mmas", "base": "pfaco"}))
    with pytest.raises(ConfigError, match="pfaco modified"):
        ExperimentSpec.from_mapping(_spec(PFACO.with_params({"rho": 0.3})))


def test_an_experiment_accepts_the_catalogue_variant_and_renamed_changes():
    variants = [
        "pfaco",
        {"name": "pf3", "base": "pfaco", "params": {"rho": 0.3}},
        {"name": "as", "plugins": catalogue().get_variant("as").names()},
    ]
    spec = ExperimentSpec.from_mapping({**_spec("pfaco"), "variants": variants})
    assert [v.label for v in spec.variants] == ["pfaco", "pf3", "as"]
