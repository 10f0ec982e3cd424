"""LeRobot policies `hierarchical_sarnn` and `single_sarnn`, registered on import.

Importing the two configuration modules registers both types with `PreTrainedConfig`; LeRobot
then finds `<Name>Policy` in the sibling `modeling_*` module and
`make_<type>_pre_post_processors` in the sibling `processor_*` module by name.
"""

from lerobot_hdpl.policies.hierarchical_sarnn.configuration_hierarchical_sarnn import HierarchicalSarnnConfig
from lerobot_hdpl.policies.single_sarnn.configuration_single_sarnn import SingleSarnnConfig

__all__ = ["HierarchicalSarnnConfig", "SingleSarnnConfig"]
