"""Generated model code. DO NOT EDIT: regenerate with `geoflap derive`.

Source: geoflap/model/derive/*.py, sha256 0253853fc47e5868df79d849c00a3c6df9bc69608b71f1e136e5ad019e90e818
"""

SOURCE_SHA256 = '0253853fc47e5868df79d849c00a3c6df9bc69608b71f1e136e5ad019e90e818'

#: (model, frame) -> module name in this package
MODULES = {
    ('flapper4', 'middle'): 'flapper4_middle',
    ('flapper4', 'middle-se2'): 'flapper4_middle_se2',
    ('flapper4', 'link3'): 'flapper4_link3',
    ('chain3', 'middle'): 'chain3_middle',
}

#: model -> what the registry needs, emitted from geoflap/model/derive/specs.py
CATALOGUE = {
    'flapper4': {
        'description': 'symmetric four-link flapper of Ross (2006)',
        'shape_names': ('theta1', 'theta2'),
        'labels': ('$\\theta_1$', '$\\theta_2$'),
        'frames': {'middle': 'flapper4_middle', 'middle-se2': 'flapper4_middle_se2', 'link3': 'flapper4_link3'},
        'default_frame': 'middle',
        'forward': ('middle', 'y'),
        'n_links': 4,
        'joints': ((1.0, 0.0), (0.0, 1.0), (1.0, 0.0)),
        'symmetric': True,
    },
    'chain3': {
        'description': 'three-link perfect-fluid swimmer (Kanso et al. 2005), middle-link frame',
        'shape_names': ('alpha1', 'alpha2'),
        'labels': ('$\\alpha_1$', '$\\alpha_2$'),
        'frames': {'middle': 'chain3_middle'},
        'default_frame': 'middle',
        'forward': ('middle', 'x'),
        'n_links': 3,
        'joints': ((1.0, 0.0), (0.0, 1.0)),
        'symmetric': False,
    },
}
