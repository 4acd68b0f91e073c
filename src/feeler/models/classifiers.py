"""The classifiers feeler ships, as scikit-learn pipelines over windows.

Every factory returns an *unfitted* :class:`~sklearn.pipeline.Pipeline` that takes windows
``(n_windows, n_channels, n_samples)`` and predicts terrain labels. They are registered in
:data:`MODELS` by name, the names the command line accepts (``--model mlp``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from sklearn.decomposition import PCA
from sklearn.ensemble import ExtraTreesClassifier
from sklearn.neural_network import MLPClassifier
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC

from feeler._registry import Registry
from feeler.errors import ParameterError
from feeler.features import FeatureExtractor

__all__ = ["MODELS", "make_model", "paper_mlp", "register_model"]

ModelFactory = Callable[..., Pipeline]
MODELS: Registry[ModelFactory] = Registry("model")


def register_model(name: str) -> Callable[[ModelFactory], ModelFactory]:
    """Register a factory ``f(*, features, channels, pca, random_state) -> Pipeline``."""
    return MODELS.register(name)


def _front(features: str, channels: Sequence[str] | None, pca: int | None) -> list:
    steps: list = [
        (
            "features",
            FeatureExtractor(features, channels=None if channels is None else list(channels)),
        ),
        ("scale", StandardScaler()),
    ]
    if pca is not None:
        if int(pca) < 1:
            raise ParameterError(f"pca must be a positive number of components, got {pca}")
        steps.append(("pca", PCA(n_components=int(pca))))
    return steps


@register_model("mlp")
def paper_mlp(
    *,
    features: str = "paper8",
    channels: Sequence[str] | None = None,
    pca: int | None = None,
    random_state: int | None = None,
    hidden_layer_sizes: tuple[int, ...] = (20, 20),
    max_iter: int = 1000,
) -> Pipeline:
    """The paper's classifier: features → standardise → [PCA] → MLP with two hidden layers of 20.

    Giguère & Dudek (ICRA 2009) trained a NETLAB network with 8 inputs, two hidden layers of
    20 neurons and one output per surface. Here it is scikit-learn's
    :class:`~sklearn.neural_network.MLPClassifier` with the L-BFGS solver (full-batch
    quasi-Newton, close in spirit to NETLAB's scaled conjugate gradients and well suited to a
    few thousand windows).
    """
    mlp = MLPClassifier(
        hidden_layer_sizes=tuple(hidden_layer_sizes),
        solver="lbfgs",
        alpha=1e-3,
        max_iter=max_iter,
        random_state=random_state,
    )
    return Pipeline([*_front(features, channels, pca), ("clf", mlp)])


@register_model("forest")
def extra_trees(
    *,
    features: str = "paper8",
    channels: Sequence[str] | None = None,
    pca: int | None = None,
    random_state: int | None = None,
    n_estimators: int = 300,
) -> Pipeline:
    """Features → standardise → [PCA] → extremely randomised trees (300 trees)."""
    clf = ExtraTreesClassifier(n_estimators=n_estimators, random_state=random_state, n_jobs=1)
    return Pipeline([*_front(features, channels, pca), ("clf", clf)])


@register_model("svm")
def rbf_svm(
    *,
    features: str = "paper8",
    channels: Sequence[str] | None = None,
    pca: int | None = None,
    random_state: int | None = None,
) -> Pipeline:
    """Features → standardise → [PCA] → RBF support vector machine (the BorealTC baseline's kind)."""
    return Pipeline([*_front(features, channels, pca), ("clf", SVC(random_state=random_state))])


def make_model(
    name: str = "mlp",
    *,
    features: str = "paper8",
    channels: Sequence[str] | None = None,
    pca: int | None = None,
    random_state: int | None = None,
) -> Pipeline:
    """Build the registered model ``name`` (``mlp``, ``forest``, ``svm`` ...)."""
    return MODELS.get(name)(
        features=features, channels=channels, pca=pca, random_state=random_state
    )
