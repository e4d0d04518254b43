# kubectl apply -k deploy/k8s   (set the image with `kustomize edit set image`)
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - registry.yaml
  - replicas.yaml
# The two roomcatd configs, one file each, shared with deploy/compose.yaml.
# The generated name carries a hash of their content (kustomize rewrites the
# pods' references), so a config change rolls the pods.
configMapGenerator:
  - name: roomcat-config
    files:
      - registry.conf
      - replica.conf
    options:
      labels:
        app.kubernetes.io/name: roomcat
images:
  - name: roomcat
    newTag: 0.1.0
