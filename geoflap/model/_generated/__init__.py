"""Generated model code. DO NOT EDIT: regenerate with `geoflap derive`.

Source: geoflap/model/derive/*.py, sha256 eda5a216c42f6f968bc7e8bb58c8977265611d35f7e93a0664d3ad4d2da431d8
"""

SOURCE_SHA256 = 'eda5a216c42f6f968bc7e8bb58c8977265611d35f7e93a0664d3ad4d2da431d8'

#: (model, frame) -> module name in this package
MODULES = {
    ('flapper4', 'middle'): 'flapper4_middle',
    ('flapper4', 'middle-se2'): 'flapper4_middle_se2',
    ('flapper4', 'link3'): 'flapper4_link3',
    ('chain3', 'middle'): 'chain3_middle',
}
