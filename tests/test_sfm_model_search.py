"""When the mapper stops starting new models: the photos left out must hold a linked group."""

from types import SimpleNamespace

from wrivinder.sfm.model_search import ModelSearch, largest_linked_group


def test_linked_groups_count_only_links_among_the_photos_given():
    names = ["a", "b", "c", "d", "e", "f"]
    pairs = [("a", "b"), ("c", "b"), ("d", "e"), ("a", "x"), ("x", "f")]  # f reaches a only through x
    assert largest_linked_group(names, pairs) == 3
    assert largest_linked_group(names + ["x"], pairs) == 5
    assert largest_linked_group(["a", "f"], []) == 1
    assert largest_linked_group([], pairs) == 0


class Manager:
    """ReconstructionManager's reads, on models given as lists of photo names."""

    def __init__(self, *models):
        self.models = [SimpleNamespace(reg_image_ids=lambda m=m: range(len(m)),
                                       image=lambda i, m=m: SimpleNamespace(name=m[i])) for m in models]

    def size(self):
        return len(self.models)

    def get(self, k):
        return self.models[k]


NAMES = [f"p{k}" for k in range(12)]
WALK = [(f"p{k}", f"p{k + 1}") for k in range(11)]


def search(manager, pairs, min_images=3):
    options = SimpleNamespace(max_num_models=50)
    found = ModelSearch(options, manager, NAMES, pairs, min_images)
    found()
    return found.stopped, options.max_num_models


def test_no_new_model_once_the_photos_left_out_hold_no_linked_group():
    under_way = ["p10", "p11"]  # the model just started: not counted as held
    assert search(Manager(NAMES[:10], under_way), WALK) == (True, 1)  # p10-p11: 2 photos, fewer than 3
    star = [("p0", name) for name in NAMES[1:]]  # each linked to a kept photo only
    assert search(Manager(NAMES[:6], under_way), star) == (True, 1)  # 6 left out, none linked to another


def test_models_go_on_while_the_photos_left_out_hold_a_linked_group():
    assert search(Manager(NAMES[:2], NAMES[2:9], ["p10", "p11"]), WALK) == (False, 50)  # p9-p11
    assert search(Manager(["p0", "p1"]), WALK) == (False, 50)  # the first model: nothing kept yet
