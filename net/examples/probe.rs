use iceoryx2::prelude::*;
use std::process::Command;
fn ls(tag: &str) {
    let o = Command::new("sh").arg("-c").arg("find /tmp/iceoryx2 /dev/shm -type f 2>/dev/null; find /tmp -maxdepth 2 -name '*iox*' 2>/dev/null").output().unwrap();
    println!("--- {tag}\n{}", String::from_utf8_lossy(&o.stdout));
}
fn main() {
    let mut cfg = Config::global_config().clone();
    cfg.global.prefix = FileName::new(b"tlprobe_").unwrap();
    cfg.global.set_root_path(&Path::new(b"/tmp/iceoryx2/tlprobe/").unwrap());
    {
        let node = NodeBuilder::new().config(&cfg).create::<ipc::Service>().unwrap();
        ls("node");
        let svc = node.service_builder(&"probe/robot11/sensors".try_into().unwrap())
            .publish_subscribe::<[u8]>().history_size(1).subscriber_max_buffer_size(4).open_or_create().unwrap();
        let p = svc.publisher_builder().initial_max_slice_len(1400).create().unwrap();
        let s = svc.subscriber_builder().create().unwrap();
        let sample = p.loan_slice_uninit(3).unwrap();
        let sample = sample.write_from_slice(&[1u8,2,3]);
        sample.send().unwrap();
        let r = s.receive().unwrap().unwrap();
        println!("got {:?}", r.payload());
        ls("svc");
    }
    ls("after drop");
}
