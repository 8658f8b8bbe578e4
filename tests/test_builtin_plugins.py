"""Every built-in plugin of issue #2 passes the conformance class."""

from acokit.testing import PluginConformance
from acokit_plugins.adpi import ADPI
from acokit_plugins.ant_system import AllAnts, Evaporation, InverseLength
from acokit_plugins.heuristics import EdgeHeuristic, GoalHeuristic
from acokit_plugins.init_uniform import UniformInit
from acokit_plugins.ltos import LTOS
from acokit_plugins.psprs import PSPRS
from acokit_plugins.random_proportional import RandomProportional


class TestUniformInit(PluginConformance):
    plugin_class = UniformInit


class TestADPI(PluginConformance):
    plugin_class = ADPI
    base_variant = "as"


class TestEdgeHeuristic(PluginConformance):
    plugin_class = EdgeHeuristic


class TestGoalHeuristic(PluginConformance):
    plugin_class = GoalHeuristic


class TestRandomProportional(PluginConformance):
    plugin_class = RandomProportional


class TestRandomProportionalKill(PluginConformance):
    plugin_class = RandomProportional
    params = {"dead_end": "kill"}


class TestEvaporation(PluginConformance):
    plugin_class = Evaporation


class TestAllAnts(PluginConformance):
    plugin_class = AllAnts


class TestInverseLength(PluginConformance):
    plugin_class = InverseLength


class TestLTOS(PluginConformance):
    plugin_class = LTOS
    base_variant = "as"


class TestPSPRS(PluginConformance):
    plugin_class = PSPRS
    base_variant = "as"
