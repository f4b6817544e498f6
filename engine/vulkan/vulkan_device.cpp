#include "vulkan/vulkan_device.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>

#include "vulkan/vulkan_check.hpp"

namespace strand::vulkan {

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

bool validationRequested() {
  const char* value = std::getenv("STRAND_VULKAN_VALIDATION");
  return value != nullptr && std::strcmp(value, "1") == 0;
}

std::vector<VkLayerProperties> instanceLayers() {
  std::uint32_t count = 0;
  check(vkEnumerateInstanceLayerProperties(&count, nullptr), "vkEnumerateInstanceLayerProperties");
  std::vector<VkLayerProperties> layers(count);
  if (count > 0) {
    check(vkEnumerateInstanceLayerProperties(&count, layers.data()), "vkEnumerateInstanceLayerProperties");
  }
  layers.resize(count);
  return layers;
}

std::vector<VkExtensionProperties> instanceExtensions() {
  std::uint32_t count = 0;
  check(vkEnumerateInstanceExtensionProperties(nullptr, &count, nullptr),
        "vkEnumerateInstanceExtensionProperties");
  std::vector<VkExtensionProperties> extensions(count);
  if (count > 0) {
    check(vkEnumerateInstanceExtensionProperties(nullptr, &count, extensions.data()),
          "vkEnumerateInstanceExtensionProperties");
  }
  extensions.resize(count);
  return extensions;
}

std::vector<VkExtensionProperties> deviceExtensions(VkPhysicalDevice device) {
  std::uint32_t count = 0;
  check(vkEnumerateDeviceExtensionProperties(device, nullptr, &count, nullptr),
        "vkEnumerateDeviceExtensionProperties");
  std::vector<VkExtensionProperties> extensions(count);
  if (count > 0) {
    check(vkEnumerateDeviceExtensionProperties(device, nullptr, &count, extensions.data()),
          "vkEnumerateDeviceExtensionProperties");
  }
  extensions.resize(count);
  return extensions;
}

bool hasExtension(const std::vector<VkExtensionProperties>& extensions, const char* name) {
  return std::any_of(extensions.begin(), extensions.end(), [name](const VkExtensionProperties& e) {
    return std::strcmp(e.extensionName, name) == 0;
  });
}

VKAPI_ATTR VkBool32 VKAPI_CALL debugCallback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                             VkDebugUtilsMessageTypeFlagsEXT /*types*/,
                                             const VkDebugUtilsMessengerCallbackDataEXT* data,
                                             void* /*user*/) {
  const char* level = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning";
  std::fprintf(stderr, "strand: vulkan validation %s: %s\n", level,
               data != nullptr && data->pMessage != nullptr ? data->pMessage : "(no message)");
  return VK_FALSE;
}

bool atLeast(std::uint32_t version, std::uint32_t major, std::uint32_t minor) {
  return version >= VK_MAKE_API_VERSION(0, major, minor, 0);
}

DeviceType mapType(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return DeviceType::DiscreteGpu;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return DeviceType::IntegratedGpu;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return DeviceType::VirtualGpu;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return DeviceType::Cpu;
    default:
      return DeviceType::Other;
  }
}

// The compute family to use: one with timestamps beats one without, and a
// compute-only family beats a graphics one (it is usually the async queue).
bool chooseQueueFamily(VkPhysicalDevice device, std::uint32_t* family, std::uint32_t* timestampBits) {
  std::uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(device, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(device, &count, families.data());
  int best = -1;
  int bestScore = -1;
  for (std::uint32_t i = 0; i < count; ++i) {
    const VkQueueFamilyProperties& f = families[i];
    if (f.queueCount == 0 || (f.queueFlags & VK_QUEUE_COMPUTE_BIT) == 0) continue;
    const int score =
        (f.timestampValidBits > 0 ? 2 : 0) + ((f.queueFlags & VK_QUEUE_GRAPHICS_BIT) == 0 ? 1 : 0);
    if (score > bestScore) {
      best = static_cast<int>(i);
      bestScore = score;
    }
  }
  if (best < 0) return false;
  *family = static_cast<std::uint32_t>(best);
  *timestampBits = families[static_cast<std::size_t>(best)].timestampValidBits;
  return true;
}

}  // namespace

std::string versionString(std::uint32_t version) {
  return std::to_string(VK_API_VERSION_MAJOR(version)) + "." + std::to_string(VK_API_VERSION_MINOR(version)) +
         "." + std::to_string(VK_API_VERSION_PATCH(version));
}

// ---------------------------------------------------------------------------
// Instance
// ---------------------------------------------------------------------------

Instance Instance::create() {
  // vkEnumerateInstanceVersion is absent from a 1.0 loader, so look it up.
  std::uint32_t loaderVersion = VK_API_VERSION_1_0;
  auto enumerateVersion = reinterpret_cast<PFN_vkEnumerateInstanceVersion>(
      vkGetInstanceProcAddr(VK_NULL_HANDLE, "vkEnumerateInstanceVersion"));
  if (enumerateVersion != nullptr) {
    check(enumerateVersion(&loaderVersion), "vkEnumerateInstanceVersion");
  }
  if (!atLeast(loaderVersion, 1, 1)) {
    throw Error(ErrorCode::BackendUnavailable, "vulkan: vkEnumerateInstanceVersion",
                "the Vulkan loader supports only " + versionString(loaderVersion) + "; 1.1 is required");
  }
  const std::uint32_t apiVersion = std::min(
      VK_MAKE_API_VERSION(0, VK_API_VERSION_MAJOR(loaderVersion), VK_API_VERSION_MINOR(loaderVersion), 0),
      VK_MAKE_API_VERSION(0, VK_API_VERSION_MAJOR(VK_HEADER_VERSION_COMPLETE),
                          VK_API_VERSION_MINOR(VK_HEADER_VERSION_COMPLETE), 0));

  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  const std::vector<VkExtensionProperties> available = instanceExtensions();
  VkInstanceCreateFlags flags = 0;
#ifdef VK_KHR_portability_enumeration
  // Lists portability drivers (MoltenVK) too; they work for compute.
  if (hasExtension(available, VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME)) {
    extensions.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
    flags |= VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR;
  }
#endif
  bool debugUtils = false;
  if (validationRequested()) {
    const std::vector<VkLayerProperties> installed = instanceLayers();
    const bool found = std::any_of(installed.begin(), installed.end(), [](const VkLayerProperties& l) {
      return std::strcmp(l.layerName, kValidationLayer) == 0;
    });
    if (found) {
      layers.push_back(kValidationLayer);
      if (hasExtension(available, VK_EXT_DEBUG_UTILS_EXTENSION_NAME)) {
        extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
        debugUtils = true;
      }
    } else {
      std::fprintf(stderr, "strand: STRAND_VULKAN_VALIDATION=1 but %s is not installed; running without it\n",
                   kValidationLayer);
    }
  }

  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "strand";
  app.applicationVersion = VK_MAKE_API_VERSION(0, 0, 1, 0);
  app.pEngineName = "strand";
  app.engineVersion = VK_MAKE_API_VERSION(0, 0, 1, 0);
  app.apiVersion = apiVersion;

  VkInstanceCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  info.flags = flags;
  info.pApplicationInfo = &app;
  info.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();

  Instance instance;
  const VkResult result = vkCreateInstance(&info, nullptr, &instance.instance_);
  if (result != VK_SUCCESS) {
    const bool missing = result == VK_ERROR_INCOMPATIBLE_DRIVER || result == VK_ERROR_INITIALIZATION_FAILED;
    throw resultError(result, "vkCreateInstance", {},
                      missing ? ErrorCode::BackendUnavailable : ErrorCode::DeviceFailure);
  }
  instance.owned_ = true;

  if (debugUtils) {
    auto createMessenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance.instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (createMessenger != nullptr) {
      VkDebugUtilsMessengerCreateInfoEXT messenger{};
      messenger.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
      messenger.messageSeverity =
          VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
      messenger.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                              VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                              VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
      messenger.pfnUserCallback = debugCallback;
      check(createMessenger(instance.instance_, &messenger, nullptr, &instance.messenger_),
            "vkCreateDebugUtilsMessengerEXT");
    }
  }
  return instance;
}

Instance Instance::borrow(VkInstance instance) noexcept {
  Instance borrowed;
  borrowed.instance_ = instance;
  borrowed.owned_ = false;
  return borrowed;
}

Instance::~Instance() {
  reset();
}

Instance::Instance(Instance&& other) noexcept
    : instance_(std::exchange(other.instance_, VK_NULL_HANDLE)),
      messenger_(std::exchange(other.messenger_, VK_NULL_HANDLE)),
      owned_(std::exchange(other.owned_, false)) {}

Instance& Instance::operator=(Instance&& other) noexcept {
  if (this != &other) {
    reset();
    instance_ = std::exchange(other.instance_, VK_NULL_HANDLE);
    messenger_ = std::exchange(other.messenger_, VK_NULL_HANDLE);
    owned_ = std::exchange(other.owned_, false);
  }
  return *this;
}

void Instance::reset() noexcept {
  if (instance_ != VK_NULL_HANDLE && owned_) {
    if (messenger_ != VK_NULL_HANDLE) {
      auto destroyMessenger = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
      if (destroyMessenger != nullptr) destroyMessenger(instance_, messenger_, nullptr);
    }
    vkDestroyInstance(instance_, nullptr);
  }
  instance_ = VK_NULL_HANDLE;
  messenger_ = VK_NULL_HANDLE;
  owned_ = false;
}

std::vector<VkPhysicalDevice> Instance::physicalDevices() const {
  std::uint32_t count = 0;
  check(vkEnumeratePhysicalDevices(instance_, &count, nullptr), "vkEnumeratePhysicalDevices");
  std::vector<VkPhysicalDevice> devices(count);
  if (count > 0) {
    const VkResult result = vkEnumeratePhysicalDevices(instance_, &count, devices.data());
    if (result != VK_SUCCESS && result != VK_INCOMPLETE)
      throw resultError(result, "vkEnumeratePhysicalDevices");
  }
  devices.resize(count);
  return devices;
}

// ---------------------------------------------------------------------------
// Physical device queries
// ---------------------------------------------------------------------------

PhysicalDeviceSupport queryPhysicalDevice(VkPhysicalDevice device, int index) {
  PhysicalDeviceSupport s;
  vkGetPhysicalDeviceProperties(device, &s.properties);
  vkGetPhysicalDeviceMemoryProperties(device, &s.memory);
  const std::uint32_t api = s.properties.apiVersion;
  const VkPhysicalDeviceLimits& limits = s.properties.limits;

  DeviceInfo& info = s.info;
  info.backend = BackendKind::Vulkan;
  info.index = index;
  info.name = s.properties.deviceName;
  info.api = "Vulkan " + versionString(api);
  info.type = mapType(s.properties.deviceType);
  // Vendor-specific encoding; replaced by the driver's own strings below.
  const std::uint32_t dv = s.properties.driverVersion;
  info.driver = "driver version " + std::to_string(dv >> 22) + "." + std::to_string((dv >> 12) & 0x3ffU) +
                "." + std::to_string(dv & 0xfffU);
  for (std::uint32_t h = 0; h < s.memory.memoryHeapCount; ++h) {
    const VkMemoryHeap& heap = s.memory.memoryHeaps[h];
    if ((heap.flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) != 0) {
      info.globalMemoryBytes = std::max<std::uint64_t>(info.globalMemoryBytes, heap.size);
    }
  }
  info.maxWorkgroupInvocations = limits.maxComputeWorkGroupInvocations;
  info.sharedMemoryBytes = limits.maxComputeSharedMemorySize;
  info.computeUnits = 0;  // core Vulkan has no query for it

  if (!atLeast(api, 1, 1)) {
    s.whyNot = "device supports Vulkan " + versionString(api) + "; 1.1 is required";
    return s;
  }

  const std::vector<VkExtensionProperties> extensions = deviceExtensions(device);
  const bool api12 = atLeast(api, 1, 2);

  // Properties: subgroup size (core 1.1) and driver strings (1.2 or extension).
  VkPhysicalDeviceSubgroupProperties subgroup{};
  subgroup.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES;
  VkPhysicalDeviceDriverProperties driver{};
  driver.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES;
  const bool hasDriverProperties = api12 || hasExtension(extensions, VK_KHR_DRIVER_PROPERTIES_EXTENSION_NAME);
  VkPhysicalDeviceMaintenance3Properties maintenance3{};
  maintenance3.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES;
  subgroup.pNext = &maintenance3;
  if (hasDriverProperties) maintenance3.pNext = &driver;
  VkPhysicalDeviceProperties2 properties2{};
  properties2.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
  properties2.pNext = &subgroup;
  vkGetPhysicalDeviceProperties2(device, &properties2);
  info.subgroupSize = subgroup.subgroupSize;
  s.maxMemoryAllocationSize = maintenance3.maxMemoryAllocationSize;
  if (hasDriverProperties && driver.driverName[0] != '\0') {
    info.driver = driver.driverName;
    if (driver.driverInfo[0] != '\0') info.driver += std::string(" ") + driver.driverInfo;
  }

  // Features: 16-bit storage (core 1.1), float16/int8 (1.2 or extension),
  // float atomics (extension only).
  VkPhysicalDevice16BitStorageFeatures storage16{};
  storage16.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_16BIT_STORAGE_FEATURES;
  VkPhysicalDeviceShaderFloat16Int8Features float16{};
  float16.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_FLOAT16_INT8_FEATURES;
  VkPhysicalDeviceShaderAtomicFloatFeaturesEXT atomicFloat{};
  atomicFloat.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_FEATURES_EXT;
  VkPhysicalDeviceFeatures2 features2{};
  features2.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2;
  features2.pNext = &storage16;
  void** tail = &storage16.pNext;
  s.float16Int8Extension = !api12 && hasExtension(extensions, VK_KHR_SHADER_FLOAT16_INT8_EXTENSION_NAME);
  s.float16Int8Available = api12 || s.float16Int8Extension;
  if (s.float16Int8Available) {
    *tail = &float16;
    tail = &float16.pNext;
  }
  s.atomicFloatExtension = hasExtension(extensions, VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME);
  if (s.atomicFloatExtension) {
    *tail = &atomicFloat;
    tail = &atomicFloat.pNext;
  }
  vkGetPhysicalDeviceFeatures2(device, &features2);

  s.shaderInt16 = features2.features.shaderInt16 == VK_TRUE;
  s.shaderInt64 = features2.features.shaderInt64 == VK_TRUE;
  s.shaderFloat64 = features2.features.shaderFloat64 == VK_TRUE;
  s.storageBuffer16BitAccess = storage16.storageBuffer16BitAccess == VK_TRUE;
  s.shaderFloat16 = s.float16Int8Available && float16.shaderFloat16 == VK_TRUE;
  s.shaderInt8 = s.float16Int8Available && float16.shaderInt8 == VK_TRUE;
  s.shaderBufferFloat32Atomics = s.atomicFloatExtension && atomicFloat.shaderBufferFloat32Atomics == VK_TRUE;
  s.shaderBufferFloat32AtomicAdd =
      s.atomicFloatExtension && atomicFloat.shaderBufferFloat32AtomicAdd == VK_TRUE;
  s.portabilitySubset = hasExtension(extensions, "VK_KHR_portability_subset");

  info.fp16 = s.shaderFloat16;
  info.fp64 = s.shaderFloat64;
  info.floatAtomics = s.shaderBufferFloat32AtomicAdd;

  if (!chooseQueueFamily(device, &s.queueFamily, &s.timestampValidBits)) {
    s.whyNot = "device has no compute queue";
    return s;
  }
  s.usable = true;
  return s;
}

// ---------------------------------------------------------------------------
// DeviceContext
// ---------------------------------------------------------------------------

namespace {

// Per buffer and for the heap; a device on the CPU (lavapipe) also lives
// within the process's host memory.
std::vector<DeviceMemoryLimit> memoryLimits(const PhysicalDeviceSupport& support) {
  std::vector<DeviceMemoryLimit> limits{
      {DeviceMemoryLimit::Scope::EachAllocation, support.maxMemoryAllocationSize, "maxMemoryAllocationSize"},
      {DeviceMemoryLimit::Scope::EachStorageBuffer, support.properties.limits.maxStorageBufferRange,
       "maxStorageBufferRange"},
      {DeviceMemoryLimit::Scope::AllLive, support.info.globalMemoryBytes, "the largest device-local heap"}};
  if (support.info.type == DeviceType::Cpu) {
    for (DeviceMemoryLimit& limit : hostMemoryLimits()) limits.push_back(std::move(limit));
  }
  return limits;
}

}  // namespace

DeviceContext::DeviceContext(Key, Instance instance, VkPhysicalDevice physicalDevice,
                             PhysicalDeviceSupport support)
    : instance_(std::move(instance)),
      physical_(physicalDevice),
      support_(std::move(support)),
      memoryBudget_(DeviceMemoryBudget::create(support_.info.name, memoryLimits(support_))) {}

DeviceContext::~DeviceContext() {
  if (device_ != VK_NULL_HANDLE && ownsDevice_) {
    vkDeviceWaitIdle(device_);  // nothing may still run; the result changes nothing here
    vkDestroyDevice(device_, nullptr);
  }
}

std::shared_ptr<DeviceContext> DeviceContext::create(int index) {
  Instance instance = Instance::create();
  const std::vector<VkPhysicalDevice> devices = instance.physicalDevices();
  if (index < 0 || static_cast<std::size_t>(index) >= devices.size()) {
    throw Error(ErrorCode::BackendUnavailable, "vulkan: create",
                "no Vulkan device #" + std::to_string(index) + " (" + std::to_string(devices.size()) +
                    " physical device(s) found)");
  }
  VkPhysicalDevice physical = devices[static_cast<std::size_t>(index)];
  PhysicalDeviceSupport support = queryPhysicalDevice(physical, index);
  if (!support.usable) {
    throw Error(ErrorCode::BackendUnavailable, "vulkan: create",
                "device #" + std::to_string(index) + " " + support.info.name + ": " + support.whyNot);
  }

  // Enable what the device offers of the optional features shaders may use.
  VkPhysicalDevice16BitStorageFeatures storage16{};
  storage16.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_16BIT_STORAGE_FEATURES;
  storage16.storageBuffer16BitAccess = support.storageBuffer16BitAccess ? VK_TRUE : VK_FALSE;
  VkPhysicalDeviceShaderFloat16Int8Features float16{};
  float16.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_FLOAT16_INT8_FEATURES;
  float16.shaderFloat16 = support.shaderFloat16 ? VK_TRUE : VK_FALSE;
  float16.shaderInt8 = support.shaderInt8 ? VK_TRUE : VK_FALSE;
  VkPhysicalDeviceShaderAtomicFloatFeaturesEXT atomicFloat{};
  atomicFloat.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_FEATURES_EXT;
  atomicFloat.shaderBufferFloat32Atomics = support.shaderBufferFloat32Atomics ? VK_TRUE : VK_FALSE;
  atomicFloat.shaderBufferFloat32AtomicAdd = support.shaderBufferFloat32AtomicAdd ? VK_TRUE : VK_FALSE;
  VkPhysicalDeviceFeatures2 features2{};
  features2.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2;
  features2.features.shaderInt16 = support.shaderInt16 ? VK_TRUE : VK_FALSE;
  features2.features.shaderInt64 = support.shaderInt64 ? VK_TRUE : VK_FALSE;
  features2.features.shaderFloat64 = support.shaderFloat64 ? VK_TRUE : VK_FALSE;
  features2.pNext = &storage16;
  void** tail = &storage16.pNext;

  std::vector<const char*> extensions;
  if (support.float16Int8Available && (support.shaderFloat16 || support.shaderInt8)) {
    if (support.float16Int8Extension) extensions.push_back(VK_KHR_SHADER_FLOAT16_INT8_EXTENSION_NAME);
    *tail = &float16;
    tail = &float16.pNext;
  }
  if (support.atomicFloatExtension) {
    extensions.push_back(VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME);
    *tail = &atomicFloat;
    tail = &atomicFloat.pNext;
  }
  if (support.portabilitySubset) extensions.push_back("VK_KHR_portability_subset");

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queueInfo{};
  queueInfo.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  queueInfo.queueFamilyIndex = support.queueFamily;
  queueInfo.queueCount = 1;
  queueInfo.pQueuePriorities = &priority;

  VkDeviceCreateInfo deviceInfo{};
  deviceInfo.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  deviceInfo.pNext = &features2;
  deviceInfo.queueCreateInfoCount = 1;
  deviceInfo.pQueueCreateInfos = &queueInfo;
  deviceInfo.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  deviceInfo.ppEnabledExtensionNames = extensions.data();

  const std::string name = support.info.name;
  auto context = std::make_shared<DeviceContext>(Key{}, std::move(instance), physical, std::move(support));
  check(vkCreateDevice(physical, &deviceInfo, nullptr, &context->device_), "vkCreateDevice", name);
  context->ownsDevice_ = true;
  vkGetDeviceQueue(context->device_, context->support_.queueFamily, 0, &context->queue_);
  return context;
}

std::shared_ptr<DeviceContext> DeviceContext::wrap(VkInstance instance, VkPhysicalDevice physicalDevice,
                                                   VkDevice device, VkQueue queue,
                                                   std::uint32_t queueFamily) {
  require(instance != VK_NULL_HANDLE && physicalDevice != VK_NULL_HANDLE && device != VK_NULL_HANDLE &&
              queue != VK_NULL_HANDLE,
          ErrorCode::InvalidArgument, "vulkan: wrap", "every native handle must be set");
  Instance borrowed = Instance::borrow(instance);
  // DeviceInfo::index is the device's position in the caller's instance.
  int index = 0;
  const std::vector<VkPhysicalDevice> devices = borrowed.physicalDevices();
  const auto it = std::find(devices.begin(), devices.end(), physicalDevice);
  if (it != devices.end()) index = static_cast<int>(it - devices.begin());

  PhysicalDeviceSupport support = queryPhysicalDevice(physicalDevice, index);
  if (!atLeast(support.properties.apiVersion, 1, 1)) {
    throw Error(ErrorCode::BackendUnavailable, "vulkan: wrap", support.info.name + ": " + support.whyNot);
  }
  std::uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physicalDevice, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(physicalDevice, &count, families.data());
  require(queueFamily < count && (families[queueFamily].queueFlags & VK_QUEUE_COMPUTE_BIT) != 0,
          ErrorCode::InvalidArgument, "vulkan: wrap",
          "queue family " + std::to_string(queueFamily) + " has no compute support");
  support.queueFamily = queueFamily;
  support.timestampValidBits = families[queueFamily].timestampValidBits;
  support.usable = true;
  support.whyNot.clear();

  auto context =
      std::make_shared<DeviceContext>(Key{}, std::move(borrowed), physicalDevice, std::move(support));
  context->device_ = device;
  context->ownsDevice_ = false;
  context->queue_ = queue;
  return context;
}

std::uint32_t DeviceContext::memoryType(std::uint32_t typeBits, VkMemoryPropertyFlags required,
                                        VkMemoryPropertyFlags preferred) const {
  const VkPhysicalDeviceMemoryProperties& memory = support_.memory;
  int fallback = -1;
  for (std::uint32_t i = 0; i < memory.memoryTypeCount; ++i) {
    if ((typeBits & (1U << i)) == 0) continue;
    const VkMemoryPropertyFlags flags = memory.memoryTypes[i].propertyFlags;
    if ((flags & required) != required) continue;
    if ((flags & preferred) == preferred) return i;
    if (fallback < 0) fallback = static_cast<int>(i);
  }
  if (fallback < 0) {
    char message[96];
    std::snprintf(message, sizeof message, "no memory type with property flags 0x%x among allowed types 0x%x",
                  static_cast<unsigned>(required), static_cast<unsigned>(typeBits));
    throw Error(ErrorCode::DeviceFailure, "vulkan: memory type", message);
  }
  return static_cast<std::uint32_t>(fallback);
}

}  // namespace strand::vulkan
