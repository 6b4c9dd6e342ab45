"""Environments: the paper's soccer shooting task (sections 5-7)."""

from issrl.envs.camera import Camera, ObjectView
from issrl.envs.car import CarModel, Primitive
from issrl.envs.soccer import LOST_POSITION, START_PRESETS, SoccerShootEnv

__all__ = ["Camera", "CarModel", "LOST_POSITION", "ObjectView", "Primitive", "START_PRESETS", "SoccerShootEnv"]
