"""The state space segmentation of section 4: data store, local models, splitting, Q transfer."""

from issrl.segmentation.datastore import DataStore
from issrl.segmentation.local_model import LocalModel, fit_local_model
from issrl.segmentation.nearest import IncrementalNearest
from issrl.segmentation.segmentation import Segmentation, Split
from issrl.segmentation.transfer import count_matrix, transfer_q, transfer_weights

__all__ = [
    "DataStore",
    "IncrementalNearest",
    "LocalModel",
    "Segmentation",
    "Split",
    "count_matrix",
    "fit_local_model",
    "transfer_q",
    "transfer_weights",
]
