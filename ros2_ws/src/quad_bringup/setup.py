from glob import glob

from setuptools import find_packages, setup

package_name = 'quad_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/scenarios', sorted(glob('scenarios/*.yaml'))),
        ('share/' + package_name + '/campaigns', sorted(glob('campaigns/*.yaml'))),
    ],
    python_requires='>=3.11',
    install_requires=['numpy', 'pyyaml', 'rosbags', 'matplotlib', 'dask', 'distributed', 'pyarrow', 'tqdm'],
    zip_safe=True,
    maintainer='quadft maintainers',
    maintainer_email='maintainers@quadft.invalid',
    description='Scenario bring-up, the quad command-line interface, bag recording, plots and reports for quadft.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'quad = quad_bringup.cli:main',
            'feedforward_node = quad_bringup.feedforward_node:main',
        ],
    },
)
