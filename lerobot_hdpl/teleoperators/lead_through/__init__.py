from lerobot_hdpl.teleoperators.lead_through.config_lead_through import LeadThroughConfig
from lerobot_hdpl.teleoperators.lead_through.lead_through import LeadThrough

__all__ = ["LeadThrough", "LeadThroughConfig"]
