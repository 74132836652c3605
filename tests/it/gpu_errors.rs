//! GPU failures are values: uncaptured wgpu errors never panic, and a lost device is reported
//! and replaced.

use crate::common;

use atelier::render::{RenderRequest, Renderer};

#[test]
fn uncaptured_errors_are_collected_not_panics() {
    let renderer = Renderer::new_headless().unwrap();
    // An invalid texture outside any error scope: wgpu's default handler would panic.
    let _ = renderer
        .context()
        .device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("invalid"),
            size: wgpu::Extent3d {
                width: 0,
                height: 0,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
    let errors = renderer.context().take_uncaptured();
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(
        errors[0].contains("invalid") || errors[0].to_lowercase().contains("dimension"),
        "{errors:?}"
    );
}

#[test]
fn a_lost_device_is_reported_and_recreated() {
    let project = common::project();
    let graph = project.load_graph("graphs/soft_glow.ron").unwrap();
    let mut renderer = Renderer::new_headless().unwrap();
    let request = RenderRequest {
        width: 64,
        height: 36,
        ..Default::default()
    };
    let before = renderer.render(&project, &graph, &request).unwrap().image;
    // Destroying the device is the loss every adapter allows (drivers also lose devices on
    // resets and GPU removal).
    renderer.context().device.destroy();
    let _ = renderer.context().wait();
    assert!(
        renderer.context().lost().is_some(),
        "the device-lost callback ran"
    );
    let after = renderer.render(&project, &graph, &request).unwrap().image;
    assert_eq!(renderer.recoveries.len(), 1, "{:?}", renderer.recoveries);
    assert!(
        renderer.recoveries[0].starts_with("the GPU device was lost"),
        "{:?}",
        renderer.recoveries
    );
    assert_eq!(before, after, "the new device renders the same image");
}

#[test]
fn adapter_choice_wants_vulkan_and_an_exact_name_match() {
    use atelier::gpu::{GpuError, choose_adapter};
    use wgpu::{AdapterInfo, Backend, DeviceType, PowerPreference};
    let adapter = |name: &str, device_type, backend| AdapterInfo {
        name: name.to_string(),
        ..AdapterInfo::new(device_type, backend)
    };
    let gl = adapter(
        "llvmpipe (LLVM 15.0.6, 256 bits)",
        DeviceType::Cpu,
        Backend::Gl,
    );
    let lavapipe = adapter(
        "llvmpipe (LLVM 15.0.6, 256 bits)",
        DeviceType::Cpu,
        Backend::Vulkan,
    );
    let gpu = adapter("NVIDIA H100", DeviceType::DiscreteGpu, Backend::Vulkan);
    let all = [gl.clone(), lavapipe.clone(), gpu.clone()];
    let high = PowerPreference::HighPerformance;
    // Unnamed: the GPU before the CPU driver, never GL.
    assert_eq!(choose_adapter(&all, None, high).unwrap(), 2);
    // Named: the Vulkan adapter among those whose name matches, ignoring case.
    assert_eq!(choose_adapter(&all, Some("LLVMpipe"), high).unwrap(), 1);
    assert_eq!(choose_adapter(&all, Some("h100"), high).unwrap(), 2);
    // GL only, or nothing: what to install.
    for adapters in [&[gl.clone()][..], &[]] {
        let e = choose_adapter(adapters, None, high).unwrap_err();
        assert!(matches!(e, GpuError::NoVulkan { .. }), "{e}");
        assert!(
            e.to_string()
                .starts_with("no Vulkan adapter: install mesa-vulkan-drivers"),
            "{e}"
        );
    }
    // Metal (macOS) and DX12 (Windows) are native backends too; GL only when asked for.
    let metal = adapter("Apple M2", DeviceType::IntegratedGpu, Backend::Metal);
    let dx12 = adapter("NVIDIA H100", DeviceType::DiscreteGpu, Backend::Dx12);
    assert_eq!(choose_adapter(&[gl.clone(), metal], None, high).unwrap(), 1);
    assert_eq!(choose_adapter(&[gl.clone(), dx12], None, high).unwrap(), 1);
    let with_gl = |b: Backend| b == Backend::Gl || b == Backend::Vulkan;
    assert_eq!(
        atelier::gpu::choose_adapter_of(std::slice::from_ref(&gl), None, high, with_gl).unwrap(),
        0
    );
    // A name that matches nothing is an error naming what there is.
    let e = choose_adapter(&all, Some("radeon"), high).unwrap_err();
    assert_eq!(
        e.to_string(),
        "WGPU_ADAPTER_NAME=`radeon` matches no adapter (it is matched against a part of the name, ignoring case); available: llvmpipe (LLVM 15.0.6, 256 bits) (Gl, Cpu), llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, Cpu), NVIDIA H100 (Vulkan, DiscreteGpu)"
    );
}

/// Out of GPU memory names the targets and sizes at stake, not wgpu's "'atelier slot N' is
/// invalid". The memory is made short with the shell's address-space limit (lavapipe's device
/// memory is the process's own): 16384² RGBA16F slots are 2 GiB each, so under a 4 GB limit
/// one of soft_glow's four slots (7516192768 bytes in all, `check --plan`) cannot be made.
#[cfg(target_os = "linux")]
#[test]
fn out_of_memory_names_the_targets_in_the_failing_slot() {
    let tmp = common::temp_project();
    let o = std::process::Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 4000000 && exec \"$0\" render graphs/soft_glow.ron --size 16384x16384 -o out.png")
        .arg(env!("CARGO_BIN_EXE_atelier"))
        // Fewer rasterizer threads: less address space taken before the targets are made.
        .env("LP_NUM_THREADS", "2")
        .current_dir(tmp.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!stderr.contains("is invalid"), "{stderr}");
    // Slot sizes from the formula: 16384 × 16384 pixels × 8 bytes (RGBA16F), 4 bytes (depth).
    let colour_slot = 16384u64 * 16384 * 8;
    let depth_slot = 16384u64 * 16384 * 4;
    assert!(
        stderr.contains(&format!("16384x16384 Rgba16Float, {colour_slot} bytes"))
            || stderr.contains(&format!("16384x16384 Depth32Float, {depth_slot} bytes")),
        "{stderr}"
    );
    assert!(
        stderr.contains(&format!("{} bytes in all", 3 * colour_slot + depth_slot)),
        "{stderr}"
    );
    let residents = [
        "`scene.color`",
        "`blur.horizontal#internal`",
        "`blur.color`",
        "`glow.color`",
        "zbuffer`",
    ];
    assert!(residents.iter().any(|r| stderr.contains(r)), "{stderr}");
    assert!(!tmp.path().join("out.png").exists());
}
