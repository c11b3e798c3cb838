"""Reference spiking agents and DNN baselines (installed as ``snn_bench.agents``)."""

from .inference import policy_fn
from .nav_ddpg import NavDdpgActor
from .neurons import IF, CurrentLIF, NonFiringLIF
from .nir_export import export_nir, export_sddpg_nir, sddpg_to_nir, to_nir
from .policies import (
    DnnA2CPolicy,
    DnnPPOPolicy,
    DnnSACPolicy,
    DnnTD3Policy,
    NetworkTD3Actor,
    PopSanPPOPolicy,
    PopSanSACPolicy,
    PopSanTD3Policy,
    RateSnnA2CPolicy,
    RateSnnTD3Policy,
    SddpgPolicy,
    SpikingTD3Policy,
)
from .popsan import PopSanActor
from .population import PopulationDecoder, PopulationEncoder
from .published import (
    PublishedDdpgPolicy,
    PublishedPolicy,
    PublishedPopSanPolicy,
    PublishedSddpgPolicy,
    load_published_ddpg,
    load_published_popsan,
    load_published_sddpg,
)
from .rate_coding import LinearIFEncoder, PoissonEncoder, RateDecoder, SignedRateEncoder
from .rate_snn import RateSNN
from .registry import (
    AGENTS,
    AgentSpec,
    agent_spec,
    load_model,
    make_model,
    register_agent,
    routed_products,
    save_model,
)
from .sddpg import SddpgActor
from .surrogate import SURROGATES, Surrogate, make_surrogate

__all__ = [
    "AGENTS",
    "IF",
    "SURROGATES",
    "AgentSpec",
    "CurrentLIF",
    "DnnPPOPolicy",
    "DnnSACPolicy",
    "DnnTD3Policy",
    "NonFiringLIF",
    "PopSanActor",
    "PopSanPPOPolicy",
    "PopSanSACPolicy",
    "PopSanTD3Policy",
    "PopulationDecoder",
    "PopulationEncoder",
    "Surrogate",
    "agent_spec",
    "export_nir",
    "load_model",
    "make_model",
    "make_surrogate",
    "policy_fn",
    "register_agent",
    "routed_products",
    "save_model",
    "to_nir",
    "NavDdpgActor",
    "PublishedDdpgPolicy",
    "PublishedPolicy",
    "PublishedPopSanPolicy",
    "PublishedSddpgPolicy",
    "load_published_ddpg",
    "load_published_popsan",
    "load_published_sddpg",
    "DnnA2CPolicy",
    "LinearIFEncoder",
    "NetworkTD3Actor",
    "SpikingTD3Policy",
    "PoissonEncoder",
    "RateDecoder",
    "RateSNN",
    "RateSnnA2CPolicy",
    "RateSnnTD3Policy",
    "SddpgActor",
    "SddpgPolicy",
    "SignedRateEncoder",
    "export_sddpg_nir",
    "sddpg_to_nir",
]
