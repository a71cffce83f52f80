"""Planar chains: validated descriptions, presets, chain files, URDF chains, Pinocchio models."""

from ikcompare.models.chain import TOPOLOGIES, Chain, make_chain
from ikcompare.models.chain_model import EE_FRAME, ChainModel
from ikcompare.models.joint import PRISMATIC, REVOLUTE, Joint
from ikcompare.models.plane_map import PlaneMap
from ikcompare.models.presets import PRESETS
from ikcompare.models.registry import chain_names, load_chain

__all__ = [
    "EE_FRAME",
    "PRESETS",
    "PRISMATIC",
    "REVOLUTE",
    "TOPOLOGIES",
    "Chain",
    "ChainModel",
    "Joint",
    "PlaneMap",
    "chain_names",
    "load_chain",
    "make_chain",
]
