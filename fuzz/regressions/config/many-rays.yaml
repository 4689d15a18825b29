rays_x: 4096
rays_y: 4096
